# deploy/examples/replay-noise.yaml: the local deployment with another executable in the force_sensor role.
#
# mrlc_force_replay adds a recorded noise trace (CSV n1,n2,n3 [N], one row per sample, repeating each trial)
# to the true contact force instead of the configured noise chain. {deployment_dir} in an argument stands
# for this file's directory. Any program that speaks the same topics
# can fill the role the same way: put its command here (see README, "Swapping the sensor-noise component").
#   deploy/launch --deployment deploy/examples/replay-noise.yaml --scenario ideal
roles:
  logger:       {command: mrlc_logger, finishes_run: true}
  learner:      {command: mrlc_learner, finishes_run: true}
  force_sensor: {command: mrlc_force_replay, args: [--trace, '{deployment_dir}/noise-trace.csv']}
  servo:        {command: mrlc_servo}
  plant:        {command: mrlc_plant}
