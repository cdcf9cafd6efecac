# deploy/examples/foxglove.yaml: deploy/local.yaml plus a live view for Foxglove, `mrlc_topic serve` as a role
# (components/topic_tool/README.md, "Watching a run live in Foxglove"): open ws://localhost:8765 in Foxglove and
# import deploy/foxglove-layout.json. It is started first, so that it listens before trial 0; it finishes
# nothing and is not required (the run does not depend on it); at the end of the run it gets SIGTERM with the
# other roles, which closes the Foxglove connection. mrlc_launch appends its common arguments to every role:
# serve reads --domain and --robot-id (it serves mrlc/robot<R>/*) and ignores the others.
roles:
  foxglove:     {command: mrlc_topic,        args: [serve, --port, "8765"], host: local, required: false}
  logger:       {command: mrlc_logger,       args: [], host: local, finishes_run: true}
  learner:      {command: mrlc_learner,      args: [], host: local, finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, args: [], host: local}
  servo:        {command: mrlc_servo,        args: [], host: local}
  plant:        {command: mrlc_plant,        args: [], host: local}
