// The typed, validated configuration of one experiment: robot, task, controller, disturbances.
//
// Every field carries its unit in its name or its comment. The YAML keys are the field names, nested as
// the structs are (e.g. plant.viscous_friction). Values are validated once, at load time, by
// config_loader.h; the mathematics receives only configurations that passed. The loader requires every
// key to be given (config/seiko_tt3000.yaml is complete); the initialisers below are the same default
// robot, for unit tests that build a Config in code.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mrlc/types.h"

namespace mrlc {

/// The task (section 4): sampling, trial length and the reference trajectory (53).
struct TaskConfig {
  double sample_rate_Hz = 244.0;   ///< f_s of the paper [Hz].
  int control_period_samples = 5;  ///< Delta = control_period_samples / f_s [samples of f_s].
  int steps = 720;                 ///< N: control steps per trial (3600 / f_s s at Delta = 5 / f_s).
  // (53), with its typos corrected: each blend is the quintic 6s^5 - 15s^4 + 10s^3, s = t / T_seg.
  double z1_start_m = 0.0;                     ///< z1d(0) [m].
  double z1_depth_m = 0.045;                   ///< z1d goes down by this much and back [m].
  int z1_segment_samples = 1500;               ///< T_seg of each half of z1d [samples of f_s].
  Vec3 theta_start = Vec3(0.0, 2.017, 1.885);  ///< theta_d(0) [m, rad, rad] (z1 entry unused: z1_start_m).
  Vec3 theta_travel = Vec3(0.0, 0.6, -0.5);    ///< theta_d(T) - theta_d(0) for joints 2, 3 [rad].
  int theta_segment_samples = 3000;            ///< T_seg of theta2d, theta3d [samples of f_s].

  double control_period_s() const { return control_period_samples / sample_rate_Hz; }
};

/// Target impedance (45) and its discretisation into G_m, H_m.
struct ReferenceModelConfig {
  enum class Discretisation { kEuler, kZeroOrderHold };
  Vec3 mass_Mm = Vec3(50, 40, 40);                         ///< diag(M_m) [kg, kg m^2, kg m^2].
  Vec3 damping_Cm = Vec3(200, 200, 200);                   ///< diag(C_m) [N s/m, N m s/rad, N m s/rad].
  Vec3 stiffness_Km = Vec3(800, 1000, 1000);               ///< diag(K_m) [N/m, N m/rad, N m/rad].
  Discretisation discretisation = Discretisation::kEuler;  ///< (49) or exact zero-order hold.
};

/// The MuJoCo engine's own choices (plant.engine: mujoco, components/mujoco).
struct MujocoConfig {
  enum class Contact {
    kHertz,   ///< the configured surface law f = k d^e + lambda d^e d_dot, as a passive force: the same physics
    kNative,  ///< MuJoCo's own soft contact of the tool with a plane, solref/solimp derived from the surface
  };
  Contact contact = Contact::kHertz;
};

/// SCARA rigid-body model (38)-(40) plus the parts of a real arm the paper leaves out.
struct PlantConfig {
  enum class Engine {
    kAnalytic,  ///< our RK4 over (38)-(40) with the Hertz-like surface (plant.h)
    kMujoco,    ///< MuJoCo, from an MJCF generated from this section and the surface (components/mujoco)
  };
  Engine engine = Engine::kAnalytic;  ///< who integrates the arm; the learner's model is always (38)-(40)
  MujocoConfig mujoco;
  Vec3 link_mass_kg = Vec3(6.0, 4.0, 2.0);       ///< m1 (vertical carriage), m2, m3 as point masses of (40) [kg].
  double link2_length_m = 0.35;                  ///< a2 [m].
  double link3_length_m = 0.30;                  ///< a3 [m].
  Vec3 rotor_inertia = Vec3(3.0, 0.4, 0.1);      ///< reflected drive inertia added to diag(M) [kg, kg m^2, kg m^2].
  Vec3 viscous_friction = Vec3(20.0, 2.0, 1.0);  ///< [N s/m, N m s/rad, N m s/rad].
  double gravity_mps2 = 9.81;                    ///< g [m/s^2], acting on z1 (v1 = m11 g in (40)).
  double counterbalance_N =
      115.0;  ///< constant upward force of the z-axis counterbalance [N] (98% of the 117.7 N weight).
  Vec3 drive_gain = Vec3(1.0, 1.0, 1.0);        ///< effort per unit command [N/u, N m/u, N m/u].
  Vec3 effort_limit = Vec3(400.0, 80.0, 40.0);  ///< |effort| saturation [N, N m, N m].
  Vec3 joint_lower = Vec3(-0.20, 0.0, 0.3);     ///< lower joint limits [m, rad, rad].
  Vec3 joint_upper = Vec3(0.10, 2.9, 2.6);      ///< upper joint limits [m, rad, rad].
  Vec3 limit_stiffness = Vec3(1e6, 1e4, 1e4);   ///< one-sided end-stop stiffness [N/m, N m/rad, N m/rad].
  Vec3 limit_damping = Vec3(1e3, 50.0, 50.0);   ///< end-stop damping, applied only inside the stop [N s/m, ...].
  int substeps = 20;                            ///< RK4 steps per control period Delta.
};

/// A horizontal surface under the end effector, acting on z1 only (frictionless steel ball: f = [f1, 0, 0]).
struct SurfaceConfig {
  bool enabled = true;
  double height_m = -0.030;         ///< nominal surface height x_s in z1 [m].
  double height_variation_m = 0.0;  ///< per-trial uniform variation of x_s, +- this [m].
  double stiffness = 1.0e4;         ///< k of f = k d^e (Hertz-like) [N / m^e].
  double exponent = 1.5;            ///< e [-]; 1.5 is Hertz, 1 is a linear spring.
  double damping = 0.0;  ///< Hunt-Crossley lambda of f = k d^e + lambda d^e d_dot, clamped >= 0 [N s / m^(e+1)].
};

/// PD part of the servo law (44).
struct ServoConfig {
  Vec3 kp = Vec3(240.0, 30.0, 7.0);  ///< K_p [u/m, u/rad, u/rad].
  Vec3 kv = Vec3(60.0, 6.0, 1.4);    ///< K_v [u s/m, u s/rad, u s/rad].
};

/// Model-based MRLC (learning.law: model_based, model_based_law.h): the learner's own model of the closed
/// loop and how it chooses m_{k+1} from it.
struct ModelBasedConfig {
  enum class Update {
    kNormOptimal,  ///< argmin |w_{k+1}|_Q^2 + lambda |m_{k+1} - m_k|^2 on the learner's model (Amann, Owens, Rogers)
    kGradient,     ///< m_k - gamma P' Q w_k on the lifted map P along the last trial
  };
  enum class Contact {
    kMeasured,    ///< surface height and stiffness fitted to the last trial's f_hat and z_hat
    kConfigured,  ///< surface.height_m and surface.stiffness x model_stiffness_scale
  };
  Update update = Update::kNormOptimal;
  double lambda = 1.0e-3;    ///< norm_optimal: weight of |m_{k+1} - m_k|^2 against |w_{k+1}|_Q^2 [-].
  double step = 1.0;         ///< beta in (0, 2): m_k + beta (m_opt - m_k); gradient: gamma = beta / |Q^(1/2) P|^2 [-].
  int model_iterations = 1;  ///< norm_optimal: Gauss-Newton iterations on the model per update, after its inverse [-].
  int model_substeps = 3;    ///< RK4 steps per Delta in the learner's model [-].
  Contact contact = Contact::kMeasured;
  double model_mass_scale = 1.0;       ///< the model's link masses and rotor inertia: the plant's x this [-].
  double model_stiffness_scale = 1.0;  ///< the model's configured surface stiffness: surface.stiffness x this [-].
};

/// Learning law (11) with the gain L(x) = [L1(x), L2(x)].
struct LearningConfig {
  enum class Gain {
    kConstant,       ///< L1, L2 constant diagonal (as the paper's (54)).
    kInertiaScaled,  ///< L2(theta) = rho * K_drive^-1 M(theta) / Delta, L1 = 0: p_bar of (50) is |1 - rho|.
  };
  enum class Law {
    kModelReference,  ///< MRLC: (11) on the impedance error w_hat (48)
    kTrajectory,      ///< baseline: a conventional ILC, (11) on the tracking error x_d(j+1) - x_hat(j+1)
    kNone,            ///< baseline: no learning, m_k = m_0 (the PD law of trial 0 throughout)
    kModelBased,      ///< model-based MRLC on w_hat (48): the learner's model chooses m_{k+1} (model_based_law.h)
  };
  Law law = Law::kModelReference;
  Gain gain = Gain::kConstant;
  Vec3 L1 = Vec3::Zero();              ///< diag(L1), on the position rows of w [u/m, u/rad, u/rad].
  Vec3 L2 = Vec3(366.0, 29.0, 6.8);    ///< diag(L2), on the velocity rows of w [u s/m, u s/rad, u s/rad].
  double rho = 0.5;                    ///< gain scale for kInertiaScaled [-].
  double forgetting_factor_psi = 0.0;  ///< psi in [0, 1) of (11).
  Vec3 bias_m0 = Vec3::Zero();         ///< m_0(j), constant over the trial [u]; also the feedforward of trial 0.
  ModelBasedConfig model_based;        ///< norm_optimal, gradient: the learner's model and update
};

/// Measurement models (A6): encoders, velocity estimate, force sensor noise.
struct MeasurementConfig {
  enum class Velocity { kTrue, kBackwardDifference };
  bool encoder_quantisation = false;
  double joint1_m_per_pulse = 1.044e-5;     ///< joint 1 resolution, already at the joint [m].
  Vec3 pulses_per_rev = Vec3(0, 600, 800);  ///< joints 2, 3 encoder lines per motor revolution.
  double quadrature = 4.0;                  ///< counts per line (x4 quadrature decoding).
  Vec3 gear_ratio = Vec3(1, 50, 50);        ///< motor turns per joint turn (joints 2, 3).
  Velocity velocity = Velocity::kTrue;      ///< true velocity, or the paper's differentiator of positions.
};

/// One stage of the force-noise chain; stages apply in order to each component of f.
struct ForceNoiseStage {
  enum class Model { kUniform, kGaussian, kQuantised, kBiasDrift, kOutlier };
  Model model = Model::kUniform;
  double bound_N = 0.0;             ///< kUniform: noise uniform in [-bound, bound] [N] (A6).
  double sigma_N = 0.0;             ///< kGaussian: standard deviation [N].
  double step_N = 0.0;              ///< kQuantised: resolution [N].
  double bias_N = 0.0;              ///< kBiasDrift: initial bias at each trial start, either sign [N].
  double drift_N_per_sqrt_s = 0.0;  ///< kBiasDrift: random-walk intensity of the bias [N / sqrt(s)].
  double probability = 0.0;         ///< kOutlier: chance per sample [-].
  double magnitude_N = 0.0;         ///< kOutlier: size of an outlier, random sign [N].
};

/// Trial-to-trial non-repeatability: (A4), (A5).
struct DisturbanceConfig {
  Vec3 fluctuation_bound = Vec3::Zero();       ///< epsilon_d: d_k(j) uniform in +-bound, added to u [u].
  Vec3 initial_position_error = Vec3::Zero();  ///< sigma_k position part uniform in +-bound [m, rad, rad].
  Vec3 initial_velocity_error = Vec3::Zero();  ///< sigma_k velocity part uniform in +-bound [m/s, rad/s, rad/s].
};

/// Convergence analysis (analysis.h).
struct AnalysisConfig {
  int horizon_trials = 50;         ///< how many trials ahead the lifted map is iterated [-].
  double growth_limit = 10.0;      ///< largest tolerated predicted transient growth of ||w||_inf [-].
  bool lifted_each_trial = false;  ///< also recompute the lifted map after every trial (costs ~ one trial each).
};

/// How the distributed plant keeps time (the in-process runner always runs as fast as it can).
struct TimingConfig {
  enum class Mode {
    kLockstep,  ///< step j advances when the command of step j has arrived: deterministic, as fast as DDS allows
    kRealtime,  ///< steps advance on the wall clock; a late command is replaced by the last one, and counted
  };
  Mode mode = Mode::kLockstep;
  double realtime_rate_Hz = 48.8;  ///< wall-clock steps per second in realtime mode (48.8 = 1 / Delta) [Hz]
  /// Realtime mode: SCHED_FIFO priority of the plant and the servo (1-99), so that the other processes on
  /// their cores cannot delay a step; 0 (default) leaves them to the normal scheduler. Needs root or
  /// CAP_SYS_NICE (without, a warning, and normal scheduling). At a rate the machine cannot keep, the two
  /// then take the cores from the force sensor, learner and logger (at 20 kHz here the run stalled).
  int realtime_priority = 0;
  /// Realtime mode: the plant and the servo keep every CPU they may run on busy with a loop at the lowest
  /// priority (SCHED_IDLE), so a CPU never halts between steps and a waking thread does not wait for it to
  /// come back: the user-space counterpart of booting with idle=poll. On a virtual machine a halted CPU is
  /// the host's to reschedule (here: 12-226 late commands in 42 trials at 1 kHz without, 0-5 with). Costs
  /// every otherwise idle cycle of those CPUs while the run lasts; in lockstep it only takes CPU time from
  /// the loop, so lockstep ignores it.
  bool keep_cpus_awake = false;
};

struct ExperimentConfig {
  int trials = 50;
  std::uint64_t seed = 1;
};

/// What the distributed run records beside its CSV files (the in-process runner ignores it).
struct RecordingConfig {
  /// The logger also writes run.mcap into the run directory: every topic of the robot it reads, as the
  /// samples travelled (omgidl schemas, CDR messages), for Foxglove Studio and the MCAP tools.
  bool mcap = false;
  /// run.mcap's chunk compression. zstd by default: the smallest file at no measurable cost to the run (the
  /// logger writes off the closed loop); lz4 where readers need speed; none for tools without either.
  enum class Compression { kZstd, kLz4, kNone };
  Compression mcap_compression = Compression::kZstd;
};

struct Config {
  std::string robot = "seiko_tt3000";
  TaskConfig task;
  ReferenceModelConfig reference_model;
  PlantConfig plant;
  SurfaceConfig surface;
  ServoConfig servo;
  LearningConfig learning;
  MeasurementConfig measurement;
  std::vector<ForceNoiseStage> force_noise;
  DisturbanceConfig disturbance;
  AnalysisConfig analysis;
  TimingConfig timing;
  ExperimentConfig experiment;
  RecordingConfig recording;
};

}  // namespace mrlc
