# Timing overlay: the distributed plant on the wall clock at 1 kHz, tuned for it (what deploy/bench runs).
#   deploy/launch --config config/timing/realtime-1khz.yaml --trials 42      # 42 x 720 steps = 30 s
# SCHED_FIFO needs root or CAP_SYS_NICE (without: a warning, normal scheduling). keep_cpus_awake busies
# every idle cycle of the CPUs plant and servo may use while the run lasts; see components/dds/README.md,
# "Time: lockstep and realtime". The in-process runner ignores timing.
timing:
  mode: realtime
  realtime_rate_Hz: 1000.0
  realtime_priority: 50
  keep_cpus_awake: true
