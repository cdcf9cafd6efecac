# Scenario "ideal": perfect sensors, no noise, no dynamics fluctuation, perfect repeatability.
# Theorem (17) with psi = eps_x0 = eps_d = eps_n = 0: the impedance error tends to zero (Remark 1).
# The surface stays at its nominal height; the contact onset still moves from trial to trial, because the
# learned motion changes.
measurement:
  encoder_quantisation: false
  velocity: exact
force_noise: []
disturbance:
  fluctuation_bound: [0.0, 0.0, 0.0]
  initial_position_error: [0.0, 0.0, 0.0]
  initial_velocity_error: [0.0, 0.0, 0.0]
surface:
  height_variation_m: 0.0
learning:
  forgetting_factor_psi: 0.0
