# Scenario "stiff-surface": a hard, steel-like surface under the ball (Hertz k = 1e6 N/m^1.5: about
# 32 kN/m of local stiffness at 10 N, against 1.5 kN/m for the default). Condition (16) still holds
# (p_bar does not depend on the surface), yet the learning diverges: the error grows trial after trial.
# `deploy/launch --check --scenario stiff-surface` must flag it before any trial runs. In contact the impedance
# error then has a zero outside the unit circle (|z| ~ 1.02): the target impedance bounces on the steel, and the
# one-step law cannot follow it. The model-based law does: --set learning.law=model_based (components/core/README.md).
surface:
  stiffness: 1.0e6
