#include "mrlc/mujoco/mujoco_engine.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mrlc/mujoco/mjcf.h"

namespace mrlc {

static_assert(mjNWARNING == 8, "MujocoEngine::warnings_seen_ holds one count per MuJoCo warning");

namespace {

const char* warning_name(int warning) {
  static const char* const names[mjNWARNING] = {"mjWARN_INERTIA",   "mjWARN_CONTACTFULL", "mjWARN_CNSTRFULL",
                                                "mjWARN_VGEOMFULL", "mjWARN_BADQPOS",     "mjWARN_BADQVEL",
                                                "mjWARN_BADQACC",   "mjWARN_BADCTRL"};
  return warning >= 0 && warning < mjNWARNING ? names[warning] : "mjWARN_?";
}

/// Compiles MJCF text from memory (a one-file VFS). Returns the model, or nullptr with MuJoCo's message.
mjModel* compile(const std::string& text, std::string& message) {
  static const char* const kFile = "seiko_tt3000.xml";
  const auto vfs = std::make_unique<mjVFS>();  // 2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  if (text.empty() || mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(text.size())) != 0) {
    message = "cannot make the model file in MuJoCo's virtual file system";
    return nullptr;
  }
  const int file = mj_findFileVFS(vfs.get(), kFile);
  std::memcpy(vfs->filedata[file], text.data(), text.size());
  char error[1024] = "";
  mjModel* model = mj_loadXML(kFile, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!model) {
    message = error[0] ? error : "mj_loadXML failed without a message";
  } else if (error[0]) {  // compiled, with a warning: our generated model should never draw one
    message = std::string("compiled with a warning: ") + error;
    mj_deleteModel(model);
    return nullptr;
  }
  return model;
}

int named(const mjModel* m, mjtObj type, const char* name, const char* what) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("MuJoCo model without its ") + what + " '" + name + "'");
  return id;
}

/// A custom numeric field of the model, of the given size.
const mjtNum* numeric(const mjModel* m, const char* name, int size) {
  const int id = named(m, mjOBJ_NUMERIC, name, "custom numeric");
  if (m->numeric_size[id] != size)
    throw std::runtime_error(std::string("MuJoCo model's custom numeric '") + name + "' has the wrong size");
  return m->numeric_data + m->numeric_adr[id];
}

bool finite(const Vec6& x) { return x.allFinite(); }

}  // namespace

// The global hooks: mjcb_passive and mju_user_warning, shared by every engine of the process.
class MujocoCallbacks {
 public:
  static void attach(MujocoEngine* engine) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (engines_.empty()) {
      if (mjcb_passive != &passive) {
        previous_passive_ = mjcb_passive;
        mjcb_passive = &passive;
      }
      if (!mju_user_warning) {
        mju_user_warning = &warning;
        own_warning_ = true;
      }
    }
    engines_.emplace_back(engine->model_.get(), engine);
  }

  static void detach(MujocoEngine* engine) {
    std::lock_guard<std::mutex> lock(mutex_);
    engines_.erase(std::remove_if(engines_.begin(), engines_.end(),
                                  [engine](const auto& entry) { return entry.second == engine; }),
                   engines_.end());
    if (engines_.empty()) {
      if (mjcb_passive == &passive) {  // else someone replaced the router: it stays valid and keeps forwarding
        mjcb_passive = previous_passive_;
        previous_passive_ = nullptr;
      }
      if (own_warning_ && mju_user_warning == &warning) mju_user_warning = nullptr;
      own_warning_ = false;
    }
  }

  /// The engine stepping on this thread: its callbacks need no lock.
  class Active {
   public:
    explicit Active(const MujocoEngine* engine) : previous_(active_) {
      active_ = engine;
      warning_text_.clear();
    }
    ~Active() { active_ = previous_; }
    Active(const Active&) = delete;
    Active& operator=(const Active&) = delete;

   private:
    const MujocoEngine* previous_;
  };

  /// The text of MuJoCo's warnings on this thread since the Active began ("" when our handler is not the one).
  static const std::string& warning_text() { return warning_text_; }

 private:
  static void passive(const mjModel* m, mjData* d) {
    const MujocoEngine* engine = active_;
    mjfGeneric forward = nullptr;
    if (!engine || engine->model_.get() != m) {
      engine = nullptr;
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [model, candidate] : engines_)
        if (model == m) engine = candidate;
      if (!engine) forward = previous_passive_;
    }
    if (engine) {
      engine->add_passive(d);
    } else if (forward) {
      forward(m, d);  // a model that is not ours: whoever had the callback before
    }
  }

  static void warning(const char* text) {
    if (warning_text_.size() > 4000) return;  // MuJoCo prints each warning once per mjData: this is a bound only
    if (!warning_text_.empty()) warning_text_ += " ";
    warning_text_ += text;
  }

  static inline std::mutex mutex_;
  static inline std::vector<std::pair<const mjModel*, const MujocoEngine*>> engines_;
  static inline mjfGeneric previous_passive_ = nullptr;
  static inline bool own_warning_ = false;
  static inline thread_local const MujocoEngine* active_ = nullptr;
  static inline thread_local std::string warning_text_;
};

void MujocoEngine::ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void MujocoEngine::DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

MujocoEngine::MujocoEngine(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                           MujocoContact contact)
    : MujocoEngine(plant, surface, control_period_s, contact, rest_contact_force(plant)) {}

MujocoEngine::MujocoEngine(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                           MujocoContact contact, double nominal_force_N)
    : contact_(contact),
      mjcf_(scara_mjcf(plant, surface, control_period_s, contact, nominal_force_N)),
      end_stops_(plant),
      surface_(surface) {
  std::string message;
  model_.reset(compile(mjcf_, message));
  if (!model_) throw std::runtime_error("MuJoCo " + mujoco_version() + " refuses the model: " + message);
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw std::runtime_error("MuJoCo cannot allocate the model's data (mj_makeData)");
  read_back(plant, surface);
  MujocoCallbacks::attach(this);
  x_ = stack(Vec3(model_->qpos0[0], model_->qpos0[1], model_->qpos0[2]), Vec3::Zero());
}

MujocoEngine::MujocoEngine(const MujocoEngine& other, CloneOf)
    : contact_(other.contact_),
      mjcf_(other.mjcf_),
      model_(mj_copyModel(nullptr, other.model_.get())),
      end_stops_(other.end_stops_),
      surface_(other.surface_),
      substeps_(other.substeps_),
      plane_(other.plane_),
      tool_(other.tool_),
      x_(other.x_),
      force_(other.force_),
      steps_(other.steps_),
      fault_(other.fault_) {
  if (!model_) throw std::runtime_error("MuJoCo cannot copy the model (mj_copyModel)");
  data_.reset(mj_copyData(nullptr, model_.get(), other.data_.get()));
  if (!data_) throw std::runtime_error("MuJoCo cannot copy the model's data (mj_copyData)");
  std::copy(std::begin(other.warnings_seen_), std::end(other.warnings_seen_), std::begin(warnings_seen_));
  MujocoCallbacks::attach(this);
}

std::unique_ptr<PhysicsEngine> MujocoEngine::clone() const {
  return std::unique_ptr<PhysicsEngine>(new MujocoEngine(*this, CloneOf{}));
}

MujocoEngine::~MujocoEngine() { MujocoCallbacks::detach(this); }

void MujocoEngine::read_back(const PlantConfig& plant, const SurfaceConfig& surface) {
  const mjModel* m = model_.get();
  if (m->nq != kJoints || m->nv != kJoints || m->nu != kJoints + 1)
    throw std::runtime_error("MuJoCo model of unexpected size (nq, nv, nu)");
  PlantConfig stops = plant;
  const mjtNum* stiffness = numeric(m, "mrlc_end_stop_stiffness", kJoints);
  const mjtNum* damping = numeric(m, "mrlc_end_stop_damping", kJoints);
  for (int i = 0; i < kJoints; ++i) {
    stops.joint_lower[i] = m->jnt_range[2 * i];
    stops.joint_upper[i] = m->jnt_range[2 * i + 1];
    stops.limit_stiffness[i] = stiffness[i];
    stops.limit_damping[i] = damping[i];
  }
  end_stops_ = ScaraModel(stops);
  SurfaceConfig law = surface;
  const mjtNum* s = numeric(m, "mrlc_surface", 4);
  law.enabled = s[0] != 0.0;
  law.stiffness = s[1];
  law.exponent = s[2];
  law.damping = s[3];
  surface_ = ContactSurface(law);
  substeps_ = static_cast<int>(numeric(m, "mrlc_substeps", 1)[0]);
  plane_ = named(m, mjOBJ_GEOM, "surface", "geom");
  tool_ = named(m, mjOBJ_GEOM, "tool", "geom");
}

double MujocoEngine::surface_height() const { return model_->geom_pos[3 * plane_ + 2]; }

void MujocoEngine::add_passive(mjData* d) const {
  const Vec3 theta(d->qpos[0], d->qpos[1], d->qpos[2]);
  const Vec3 theta_dot(d->qvel[0], d->qvel[1], d->qvel[2]);
  Vec3 tau = end_stops_.joint_limit_effort(theta, theta_dot);
  if (contact_ == MujocoContact::kHertz) tau += surface_.force(theta, theta_dot, surface_height());
  for (int i = 0; i < kJoints; ++i) d->qfrc_passive[i] += tau[i];
}

void MujocoEngine::reset(const Vec6& x0, double surface_height) {
  mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  m->geom_pos[3 * plane_ + 2] = surface_height;
  for (int i = 0; i < kJoints; ++i) {
    d->qpos[i] = x0[i];
    d->qvel[i] = x0[kJoints + i];
  }
  x_ = x0;
  steps_ = 0;
  std::fill(std::begin(warnings_seen_), std::end(warnings_seen_), 0);
  fault_.clear();
  if (!finite(x_)) {
    fault_ = "the initial state is not finite";
    force_.setZero();
    return;
  }
  update_force();
}

void MujocoEngine::step(const Vec3& command, const Vec3& fluctuation) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const Vec3 u = command + fluctuation;
  for (int i = 0; i < kJoints; ++i) d->ctrl[i] = u[i];
  {
    const MujocoCallbacks::Active active(this);
    for (int s = 0; s < substeps_; ++s) {
      mj_step(m, d);
      check_warnings(s);
    }
  }
  ++steps_;
  for (int i = 0; i < kJoints; ++i) {
    x_[i] = d->qpos[i];
    x_[kJoints + i] = d->qvel[i];
  }
  if (!finite(x_)) {
    if (fault_.empty())
      fault_ = "the state is not finite after control step " + std::to_string(steps_ - 1) + " (MuJoCo's RK4 diverged)";
    force_.setZero();
    return;
  }
  update_force();
}

void MujocoEngine::check_warnings(int substep) {
  const mjData* d = data_.get();
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number > warnings_seen_[i] && fault_.empty()) {
      char where[160];
      std::snprintf(where, sizeof where, "MuJoCo warning %s at control step %ld, substep %d of %d (info %d)",
                    warning_name(i), steps_, substep + 1, substeps_, d->warning[i].lastinfo);
      fault_ = where;
      const std::string& text = MujocoCallbacks::warning_text();
      fault_ += text.empty() ? std::string(": ") + mju_warningText(i, d->warning[i].lastinfo) : ": " + text;
    }
    warnings_seen_[i] = d->warning[i].number;
  }
}

void MujocoEngine::update_force() {
  if (contact_ == MujocoContact::kHertz) return;  // contact_force() evaluates the law at x_
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  {
    const MujocoCallbacks::Active active(this);
    mj_forward(m, d);  // the contact and its force at the state the period ended in
  }
  force_.setZero();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if ((c.geom1 == plane_ && c.geom2 == tool_) || (c.geom1 == tool_ && c.geom2 == plane_)) {
      mjtNum f[6];
      mj_contactForce(m, d, i, f);  // in the contact frame: f[0] the normal force, pushing the geoms apart
      force_[0] += f[0];            // the normal is +z, the contact's Jacobian on z1 is 1 and 0 on theta2, theta3
    }
  }
}

Vec3 MujocoEngine::contact_force() const {
  if (contact_ == MujocoContact::kHertz) return surface_.force(position(x_), velocity(x_), surface_height());
  return force_;
}

std::string mujoco_check(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                         MujocoContact contact) {
  return mujoco_check(plant, surface, control_period_s, contact, rest_contact_force(plant));
}

std::string mujoco_check(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                         MujocoContact contact, double nominal_force_N) {
  std::string text;
  try {
    text = scara_mjcf(plant, surface, control_period_s, contact, nominal_force_N);
  } catch (const std::exception& e) {
    return std::string("no MuJoCo model: ") + e.what();
  }
  std::string message;
  mjModel* model = compile(text, message);
  if (!model) return "MuJoCo " + mujoco_version() + " refuses the model: " + message;
  mj_deleteModel(model);
  return {};
}

std::string mujoco_version() { return mj_versionString(); }

}  // namespace mrlc
