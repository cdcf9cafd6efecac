# deploy/examples/udp.yaml: every role on this host, like deploy/local.yaml, but over UDPv4 only (no shared
# memory), so that a capture on the loopback interface (tshark -i lo) sees the samples.
transport: udp
roles:
  logger:       {command: mrlc_logger,       args: [], host: local, finishes_run: true}
  learner:      {command: mrlc_learner,      args: [], host: local, finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, args: [], host: local}
  servo:        {command: mrlc_servo,        args: [], host: local}
  plant:        {command: mrlc_plant,        args: [], host: local}
