# Baseline "trajectory-ilc": a conventional trajectory-tracking ILC on the same task. It learns from the
# tracking error e(j) = x_d(j+1) - x_hat(j+1) instead of the impedance error (48), with the law (11)
#   m_{k+1}(j) = m_k(j) + L1 (theta_d - theta)(j+1) + L2 (theta_d_dot - theta_dot)(j+1)
# (Arimoto's PD-type ILC). Its gains are the servo's own K_p, K_v: a standard choice that converges in
# free motion here (deploy/launch --check predicts it, spectral radius 0.93); MRLC's L2 on the velocity
# error alone is predicted to diverge (growth > 1e25 within 50 trials) and does.
# In contact it tracks theta_d by pressing into the surface, so it cannot reach the target impedance.
#   deploy/launch --in-process --scenario ideal --config config/baselines/trajectory-ilc.yaml
learning:
  law: trajectory
  gain: constant
  L1: [240.0, 30.0, 7.0]             # = servo.kp [u/m, u/rad, u/rad]
  L2: [60.0, 6.0, 1.4]               # = servo.kv [u s/m, u s/rad, u s/rad]
