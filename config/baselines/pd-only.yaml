# Baseline "pd-only": no learning. Every trial runs the servo law (44) with m_k = m_0, i.e. the PD
# controller of the paper's trial 0. Overlay it on any scenario:
#   deploy/launch --in-process --scenario ideal --config config/baselines/pd-only.yaml
learning:
  law: none
