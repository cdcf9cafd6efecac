# deploy/examples/netns-hosts.yaml: the five roles on three "machines" that are network namespaces of this
# one: plant and force_sensor on mrlc-a, servo on mrlc-b, learner and logger on mrlc-c. As root:
#
#   mrlc_launch --deployment deploy/examples/netns-hosts.yaml --config config/seiko_tt3000.yaml
#
# The namespaces must exist and reach each other (tests/e2e/hosts_test.sh builds such a network: veth pairs
# to a bridge, 10.187.0.1-3/24, a multicast route 224.0.0.0/4 on eth0). mrlc_launch runs each role as
# `ip netns exec NAME <command>`. The roles are on several hosts, so transport auto means UDPv4 only
# (shared memory does not cross namespaces). Multicast discovery; for a Discovery Server instead, e.g.
#   discovery: {mode: server, server: 10.187.0.3:11811, host: "netns:mrlc-c"}
#
# The roles span several hosts, so the deployment must say how it is secured. With the keystore below (made
# once with `deploy/keys init keys --deployment deploy/examples/netns-hosts.yaml`, in the checkout's top
# directory), every role authenticates and encrypts; `security: none` would run unsecured, with a warning.
security: {keystore: ../../keys}
roles:
  logger:       {command: mrlc_logger,       host: "netns:mrlc-c", finishes_run: true}
  learner:      {command: mrlc_learner,      host: "netns:mrlc-c", finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, host: "netns:mrlc-a"}
  servo:        {command: mrlc_servo,        host: "netns:mrlc-b"}
  plant:        {command: mrlc_plant,        host: "netns:mrlc-a"}
