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
#
# Security: the roles cross a network, so they authenticate and encrypt with the keystore `keys` (relative to
# this file: deploy/keys init keys --deployment deploy/examples/ssh-hosts.yaml, in the checkout's top
# directory). The keystore must be at the same absolute path on every machine: copy public/ and the
# enclaves of the roles that run there (robot-pc: enclaves/robot0/plant and force_sensor; servo-pc:
# enclaves/robot0/servo), e.g. `rsync -a --chmod=go-rwx keys/public keys/enclaves robot@robot-pc:$PWD/keys/`
# (then remove the other roles' enclaves there); never private/, which holds the CA keys.
# With a keystore, discovery is multicast: DDS Security with the Discovery Server is not supported yet. An
# unsecured deployment over a network without multicast can use it instead:
#   security: none
#   discovery: {mode: server, server: 192.168.10.1:11811, host: local}   # this machine's address
security: {keystore: ../../keys}
roles:
  logger:       {command: mrlc_logger,       finishes_run: true}
  learner:      {command: mrlc_learner,      finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, host: robot@robot-pc}
  servo:        {command: mrlc_servo,        host: robot@servo-pc}
  plant:        {command: mrlc_plant,        host: robot@robot-pc}
