# Scenario "paper": the conditions of the experiment of section 4, as far as the paper states them.
#   - encoders: 0.01044 mm a pulse on z1; 600 and 800 lines on the joint 2 and 3 motors, x4 quadrature,
#     100:1 harmonic gears; velocity from the paper's differentiator of measured positions
#   - bounded force noise (A6): uniform in +-0.1 N on each component
#   - small re-initialisation error (A4): +-0.1 mm on z1, +-0.5 mrad on theta2, theta3
#   - small dynamics fluctuation (A5): +-0.2 N on z1, +-0.01 N m on theta2, theta3
#   - the contact height moves by up to +-2 mm from trial to trial
# The learning gain is lowered to rho = 0.1 (L2 = 0.1 M_ii / Delta): the encoder counts reach w_hat (52)
# through the second difference of positions (one count of joint 2 is 1.3 mrad/s at Delta = 20.5 ms), and
# the learning law (11) integrates what it sees. At rho = 0.5 that noise lifts the true impedance error of the
# free joints above its trial-0 value; at rho = 0.1 every joint's error falls (2x to 4x) and settles.
measurement:
  encoder_quantisation: true
  gear_ratio: [1, 100, 100]
  velocity: backward_difference
force_noise:
  - {model: uniform, bound_N: 0.1}
disturbance:
  fluctuation_bound: [0.2, 0.01, 0.01]
  initial_position_error: [1.0e-4, 5.0e-4, 5.0e-4]
  initial_velocity_error: [0.0, 0.0, 0.0]
surface:
  height_variation_m: 0.002
learning:
  L2: [73.2, 5.8, 1.36]
  model_based:
    step: 0.07
