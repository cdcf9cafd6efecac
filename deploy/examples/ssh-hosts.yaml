# deploy/examples/ssh-hosts.yaml: the plant and its force sensor on the robot's computer, the servo on a
# second one, learner and logger on this machine, over ssh. Replace the destinations with yours.
#
#   mrlc_launch --deployment deploy/examples/ssh-hosts.yaml --config config/seiko_tt3000.yaml
#
# Assumptions (not checked by the launcher):
# - key-based ssh from here to every destination without a prompt (ssh runs with -o BatchMode=yes);
# - the same build at the same absolute path on every machine (commands are resolved here, e.g.
#   /home/me/mrlc/build/bin/mrlc_plant), and the same checkout at the same path: the remote command starts
#   with `cd <the launcher's working directory>`, so relative --config files and --out mean the same there;
# - the logger and learner write the run directory on their machine: keep them here (as below) or use a
#   shared filesystem;
# - the machines reach each other over UDP; multicast discovery needs one multicast-capable network,
#   otherwise use the Discovery Server below (its port open to the clients).
# Each remote role runs as `ssh -o BatchMode=yes -tt -- DEST "cd DIR && exec env MRLC_DDS_...=... CMD ARGS"`:
# with -tt it gets SIGHUP when the launcher stops it (ssh ends) or dies; its stderr arrives on stdout.
discovery:
  mode: server
  server: 192.168.10.1:11811   # this machine's address on the robot network
  host: local
roles:
  logger:       {command: mrlc_logger,       finishes_run: true}
  learner:      {command: mrlc_learner,      finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, host: robot@robot-pc}
  servo:        {command: mrlc_servo,        host: robot@servo-pc}
  plant:        {command: mrlc_plant,        host: robot@robot-pc}
