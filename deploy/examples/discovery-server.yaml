# deploy/examples/discovery-server.yaml: every role on this host, discovery through a Fast DDS Discovery
# Server instead of multicast (for networks without multicast).
#
#   deploy/launch --deployment deploy/examples/discovery-server.yaml
#   mrlc_launch --deployment deploy/examples/discovery-server.yaml --discovery-server 127.0.0.1:11900   # another port
#
# mrlc_launch starts `mrlc_discovery_server -i 0 -l 127.0.0.1 -p 11811` (the same server as Fast DDS's own
# `fastdds discovery`, built with the MRLC types) as the role discovery_server, before the others, and stops
# it at the end. Every role is a client of it
# (MRLC_DDS_DISCOVERY_SERVER=127.0.0.1:11811). With start_server: false the roles connect to a server that is
# already running, e.g. `fastdds discovery -i 0 -l 192.168.1.10 -p 11811` on another machine.
discovery:
  mode: server              # multicast (default) | server
  server: 127.0.0.1:11811   # IPv4:port the server listens on and the clients connect to
  start_server: true        # the launcher starts it (default true)
  host: local               # where: local, netns:NAME or an ssh destination (default local)
roles:
  logger:       {command: mrlc_logger,       finishes_run: true}
  learner:      {command: mrlc_learner,      finishes_run: true}
  force_sensor: {command: mrlc_force_sensor}
  servo:        {command: mrlc_servo}
  plant:        {command: mrlc_plant}
