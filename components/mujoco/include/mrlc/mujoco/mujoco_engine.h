// The MuJoCo engine behind the plant's engine contract (physics_engine.h): the TT3000 of mjcf.h, loaded from
// memory, stepped by MuJoCo's RK4.
//
// One control period is plant.substeps calls of mj_step with ctrl = u(j) + d_k(j) held (zero-order hold).
// The end stops' one-sided spring-damper law (ScaraModel::joint_limit_effort) and, in hertz mode, the
// surface's law (ContactSurface::force) enter qfrc_passive through mjcb_passive, at every stage of RK4, with
// the parameters read back from the compiled model. mjcb_passive is one global pointer: the first engine of
// the process installs a router that finds the engine of the mjModel it is called with (the engine stepping
// on this thread first, then a registry), calls the callback it replaced for any other model, and the last
// engine puts that callback back (unless someone replaced the router meanwhile: then the router stays, and
// keeps forwarding). mju_user_warning is taken over the same way when nobody has set it, so that MuJoCo's
// warnings reach fault() instead of stdout and MUJOCO_LOG.TXT. Engines on different threads may step at the
// same time; one engine is not to be used by two threads at once.
#pragma once

#include <memory>
#include <string>

#include "mrlc/config.h"
#include "mrlc/contact.h"
#include "mrlc/mujoco/contact_mode.h"
#include "mrlc/physics_engine.h"
#include "mrlc/scara.h"
#include "mrlc/types.h"

struct mjModel_;
struct mjData_;

namespace mrlc {

class MujocoEngine final : public PhysicsEngine {
 public:
  /// Builds the MJCF (scara_mjcf; native contact linearised at rest_contact_force(plant)) and compiles it.
  /// Throws std::runtime_error naming MuJoCo's message when MuJoCo refuses (or warns about) the model.
  MujocoEngine(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s, MujocoContact contact);
  /// The same, native contact linearised at the given nominal force [N] (e.g. task_contact_force(config)).
  MujocoEngine(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s, MujocoContact contact,
               double nominal_force_N);
  ~MujocoEngine() override;
  MujocoEngine(const MujocoEngine&) = delete;
  MujocoEngine& operator=(const MujocoEngine&) = delete;

  /// mj_resetData, then qpos, qvel from x0 and the plane to the given height (model geom_pos); clears fault().
  void reset(const Vec6& x0, double surface_height) override;
  /// ctrl = command + fluctuation, then plant.substeps mj_step calls.
  void step(const Vec3& command, const Vec3& fluctuation) override;
  /// [qpos, qvel] after the last period.
  const Vec6& state() const override { return x_; }
  /// hertz: ContactSurface::force at the current state; native: [f_n, 0, 0], the normal force of the
  /// tool-plane contact (mj_contactForce) at the current state, 0 without contact.
  Vec3 contact_force() const override;
  /// The first fault since reset(): MuJoCo's warning (which one, at which control step and substep, and its
  /// text) or a state that is not finite at the end of a period; "" while there is none.
  std::string fault() const override { return fault_; }
  const char* name() const override { return "mujoco"; }
  /// Another engine over a copy of the model and of its data (mj_copyModel, mj_copyData): the same state.
  std::unique_ptr<PhysicsEngine> clone() const override;

  // ---- Beyond the contract: for tests, tools and metadata.
  MujocoContact contact() const { return contact_; }
  const std::string& mjcf() const { return mjcf_; }
  const mjModel_* model() const { return model_.get(); }
  mjData_* data() { return data_.get(); }
  int substeps() const { return substeps_; }
  double surface_height() const;
  /// Control periods since reset().
  long steps() const { return steps_; }

 private:
  friend class MujocoCallbacks;
  struct CloneOf {};
  MujocoEngine(const MujocoEngine& other, CloneOf);
  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };

  void read_back(const PlantConfig& plant, const SurfaceConfig& surface);
  /// The passive callback's share: end stops, and the surface in hertz mode, added to qfrc_passive.
  void add_passive(mjData_* d) const;
  void check_warnings(int substep);
  void update_force();

  MujocoContact contact_;
  std::string mjcf_;
  std::unique_ptr<mjModel_, ModelDeleter> model_;
  std::unique_ptr<mjData_, DataDeleter> data_;
  // Read back from the compiled model (mjcf.h): the end-stop law and the surface law the callback applies.
  ScaraModel end_stops_;
  ContactSurface surface_;
  int substeps_ = 1;
  int plane_ = -1, tool_ = -1;  // geom ids
  Vec6 x_ = Vec6::Zero();
  Vec3 force_ = Vec3::Zero();  // native: the contact force at x_
  long steps_ = 0;
  int warnings_seen_[8] = {};  // d->warning[i].number when last looked at (mjNWARNING = 8 in MuJoCo 2.2)
  std::string fault_;
};

/// "" when MuJoCo compiles the model of this configuration, else its refusal (the launcher exits 2 on it).
std::string mujoco_check(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                         MujocoContact contact);
/// The same for the model of the engine whose native contact is linearised at the given nominal force [N].
std::string mujoco_check(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                         MujocoContact contact, double nominal_force_N);
/// MuJoCo's version, e.g. "2.2.2" (mj_versionString).
std::string mujoco_version();

}  // namespace mrlc
