# deploy/examples/replay-recording.yaml: the local deployment whose force sensor plays the measured forces
# of a recorded run (README, "Swapping the sensor-noise component", the third way).
#
# mrlc_force_replay --recording RUN.mcap reads mrlc/robot<R>/force_trace of the logger's run.mcap (a run with
# recording.mcap: true) or of an `mrlc_topic record` file: reading (trial k, step j) of this run is the
# recorded measured force of (k, j), whatever this run's true force; the plant_trace of this run paces it.
# A recording that does not hold every trial of this run, with its N, is refused (exit 2). The path is
# relative to the directory the launch is run from ({deployment_dir} would be this file's directory):
#   deploy/launch --set 'force_noise=[{model: gaussian, sigma_N: 0.1}]' --set recording.mcap=true --trials 5 --out runs/noisy
#   deploy/launch --deployment deploy/examples/replay-recording.yaml --trials 5 --out runs/replayed
roles:
  logger:       {command: mrlc_logger, finishes_run: true}
  learner:      {command: mrlc_learner, finishes_run: true}
  force_sensor: {command: mrlc_force_replay, args: [--recording, runs/noisy/run.mcap]}
  servo:        {command: mrlc_servo}
  plant:        {command: mrlc_plant}
