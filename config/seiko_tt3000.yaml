# Default configuration: the SEIKO TT3000 SCARA robot on the paper's impedance task of section 4.
#
#   sampling f_s = 244 Hz, control period Delta = 5 / f_s, N = 720 control steps per trial,
#   reference trajectory (53), target impedance (45)
#   M_m = diag(50, 40, 40), C_m = diag(200, 200, 200), K_m = diag(800, 1000, 1000).
#
# Every key is required (the loader refuses a missing or an unknown key); the values equal the
# initialisers of mrlc::Config in components/core/include/mrlc/config.h, which a unit test checks.
# Later files and --set key.path=value overrides replace single values of this one.
# Joint order everywhere: [z1 (vertical, prismatic), theta2, theta3 (revolute)]; u is a drive command unit.

robot: seiko_tt3000                # robot name [-]

task:                              # sampling, trial length and the reference trajectory (53)
  sample_rate_Hz: 244.0            # f_s, the sampling rate [Hz]
  control_period_samples: 5        # Delta = control_period_samples / f_s [samples of f_s]
  steps: 720                       # N, control steps per trial [-]
  z1_start_m: 0.0                  # z1d(0) [m]
  z1_depth_m: 0.045                # z1d goes down by this much and back [m]
  z1_segment_samples: 1500         # T_seg of each half of z1d [samples of f_s]
  theta_start: [0.0, 2.017, 1.885]   # theta_d(0) [m, rad, rad]; entry 1 unused (z1_start_m)
  theta_travel: [0.0, 0.6, -0.5]     # theta_d(T) - theta_d(0) for joints 2, 3 [-, rad, rad]
  theta_segment_samples: 3000      # T_seg of theta2d, theta3d [samples of f_s]

reference_model:                   # target impedance (45), discretised into G_m, H_m
  mass_Mm: [50, 40, 40]            # diag(M_m) [kg, kg m^2, kg m^2]
  damping_Cm: [200, 200, 200]      # diag(C_m) [N s/m, N m s/rad, N m s/rad]
  stiffness_Km: [800, 1000, 1000]  # diag(K_m) [N/m, N m/rad, N m/rad]
  discretisation: euler            # euler (49) | zoh (exact zero-order hold)

plant:                             # SCARA rigid-body model (38)-(40) plus the parts the paper leaves out
  engine: analytic                 # analytic (our RK4 over (38)-(40)) | mujoco (MuJoCo, from an MJCF of this section)
  mujoco:
    contact: hertz                 # hertz (the surface law below, as a passive force) | native (MuJoCo's soft contact)
  link_mass_kg: [6.0, 4.0, 2.0]    # m1 (vertical carriage), m2, m3 as point masses of (40) [kg]
  link2_length_m: 0.35             # a2 [m]
  link3_length_m: 0.30             # a3 [m]
  rotor_inertia: [3.0, 0.4, 0.1]   # reflected drive inertia added to diag(M) [kg, kg m^2, kg m^2]
  viscous_friction: [20.0, 2.0, 1.0]   # [N s/m, N m s/rad, N m s/rad]
  gravity_mps2: 9.81               # g, acting on z1 [m/s^2]
  counterbalance_N: 115.0          # constant upward force of the z-axis counterbalance [N] (98% of the 117.7 N weight)
  drive_gain: [1.0, 1.0, 1.0]      # effort per unit command [N/u, N m/u, N m/u]
  effort_limit: [400.0, 80.0, 40.0]    # |effort| saturation [N, N m, N m]
  joint_lower: [-0.20, 0.0, 0.3]   # lower joint limits [m, rad, rad]
  joint_upper: [0.10, 2.9, 2.6]    # upper joint limits [m, rad, rad]
  limit_stiffness: [1.0e6, 1.0e4, 1.0e4]   # one-sided end-stop stiffness [N/m, N m/rad, N m/rad]
  limit_damping: [1.0e3, 50.0, 50.0]       # end-stop damping, inside the stop only [N s/m, N m s/rad, N m s/rad]
  substeps: 20                     # RK4 steps per control period Delta [-]

surface:                           # horizontal surface under the end effector, acting on z1 only
  enabled: true                    # true | false
  height_m: -0.030                 # nominal surface height x_s in z1 [m]
  height_variation_m: 0.0          # per-trial uniform variation of x_s, +- this [m]
  stiffness: 1.0e4                 # k of f = k d^e [N/m^e]
  exponent: 1.5                    # e [-]: 1.5 Hertz contact, 1 linear spring; in [1, 3]
  damping: 0.0                     # Hunt-Crossley lambda of f = k d^e + lambda d^e d_dot [N s/m^(e+1)]

servo:                             # PD part of the servo law (44)
  # Paper (54): Kp = diag(10, 10, 250), Kv = diag(12, 12, 100), in the paper's hardware units
  # (DAC counts), not SI; taken as SI they violate (50).
  kp: [240.0, 30.0, 7.0]           # diag(K_p) [u/m, u/rad, u/rad]
  kv: [60.0, 6.0, 1.4]             # diag(K_v) [u s/m, u s/rad, u s/rad]

learning:                          # learning law (11) with the gain L(x) = [L1(x), L2(x)]
  law: model_reference             # model_reference (MRLC, on w_hat) | trajectory (baseline ILC on x_d - x_hat) | none (PD only)
                                   # | model_based (model-based MRLC on w_hat: the keys of model_based below)
  gain: constant                   # constant (L1, L2 below) | inertia_scaled (L2 = rho K_drive^-1 M(theta) / Delta, L1 = 0)
  L1: [0.0, 0.0, 0.0]              # diag(L1), on the position rows of w [u/m, u/rad, u/rad]
  # Paper (54): L2 = diag(80, 80, 4000), in the paper's hardware units (DAC counts), not SI;
  # taken as SI they violate (50).
  L2: [366.0, 29.0, 6.8]           # diag(L2), on the velocity rows of w [u s/m, u s/rad, u s/rad]
  rho: 0.5                         # gain scale of inertia_scaled, in (0, 10); (50) needs rho < 2 [-]
  forgetting_factor_psi: 0.0       # psi of (11), in [0, 1) [-]
  bias_m0: [0.0, 0.0, 0.0]         # m_0(j), constant over the trial; also the feedforward of trial 0 [u]
  model_based:                     # law model_based: the learner's own model of the closed loop and its update
    update: norm_optimal           # norm_optimal (argmin |w_k+1|^2 + lambda |m_k+1 - m_k|^2) | gradient (m_k - gamma P'Q w_k)
    lambda: 1.0e-3                 # norm_optimal: weight of |m_k+1 - m_k|^2 against |w_k+1|^2, w as force M_ii w / Delta [-], > 0
    step: 1.0                      # beta in (0, 2): m_k+1 = m_k + beta (m_opt - m_k); gradient: gamma = beta / |Q^1/2 P|^2 [-]
    model_iterations: 1            # norm_optimal: Gauss-Newton iterations on the model per update, 1-50 [-]
    model_substeps: 3              # RK4 steps per Delta in the learner's model, 1-1000 [-]
    contact: measured              # measured (height, stiffness fitted to the last trial's f_hat, z_hat) | configured
    model_mass_scale: 1.0          # the model's link masses and rotor inertia = the plant's x this, in [0.1, 10] [-]
    model_stiffness_scale: 1.0     # the model's configured surface stiffness = surface.stiffness x this, in [0.01, 100] [-]

measurement:                       # measurement models (A6)
  encoder_quantisation: false      # quantise joint positions to encoder counts: true | false
  joint1_m_per_pulse: 1.044e-5     # joint 1 resolution, at the joint [m]
  pulses_per_rev: [0, 600, 800]    # encoder lines per motor revolution, joints 2, 3 (entry 1 unused) [-]
  quadrature: 4.0                  # counts per line (x4 quadrature decoding) [-]
  gear_ratio: [1, 50, 50]          # motor turns per joint turn (joints 2, 3) [-]
  velocity: exact                  # exact (true velocity) | backward_difference (the paper's differentiator)

# Force-sensor noise: stages applied in order to each component of f. Each stage has the key model
# and exactly that model's parameters:
#   {model: uniform, bound_N: B}          uniform in [-B, B] [N] (A6)
#   {model: gaussian, sigma_N: S}         standard deviation [N]
#   {model: quantised, step_N: Q}         resolution [N]
#   {model: bias_drift, bias_N: B0, drift_N_per_sqrt_s: D}   initial bias per trial [N], random walk [N/sqrt(s)]
#   {model: outlier, probability: P, magnitude_N: A}          chance per sample [-], size with random sign [N]
force_noise: []

disturbance:                       # trial-to-trial non-repeatability (A4), (A5)
  fluctuation_bound: [0.0, 0.0, 0.0]         # epsilon_d: d_k(j) uniform in +- this, added to u [u]
  initial_position_error: [0.0, 0.0, 0.0]    # sigma_k position part, uniform in +- this [m, rad, rad]
  initial_velocity_error: [0.0, 0.0, 0.0]    # sigma_k velocity part, uniform in +- this [m/s, rad/s, rad/s]

analysis:                          # convergence analysis of the lifted trial-to-trial map
  horizon_trials: 50               # how many trials ahead the lifted map is iterated [-]
  growth_limit: 10.0               # largest tolerated predicted transient growth of ||w||_inf [-], > 1
  lifted_each_trial: false         # also recompute the lifted map after every trial: true | false

timing:                            # how the distributed plant keeps time (the in-process runner ignores it)
  mode: lockstep                   # lockstep (step j waits for command j) | realtime (wall clock; late commands held)
  realtime_rate_Hz: 48.8           # wall-clock steps per second in realtime mode; 48.8 = 1 / Delta [Hz]
  realtime_priority: 0             # realtime mode: SCHED_FIFO priority of plant and servo, 1-99; 0 = normal scheduling [-]
  keep_cpus_awake: false           # realtime mode: plant and servo busy-poll every idle CPU (SCHED_IDLE): no halted CPU to wake

experiment:
  trials: 50                       # number of trials [-]
  seed: 1                          # random seed, unsigned 64-bit integer [-]

recording:                         # what the distributed run records beside its CSV files (not the in-process runner)
  mcap: false                      # the logger also writes run.mcap, every topic it reads, for Foxglove: true | false
  mcap_compression: zstd           # run.mcap's chunks: zstd (smallest) | lz4 | none
