# deploy/local.yaml: every role on this host.
#
# mrlc_launch starts the roles in this order.
#   command       without '/', looked for beside mrlc_launch (build/bin), then on PATH; with '/', relative to
#                 this file's directory
#   args          the role's own arguments, before the common ones (default []); {deployment_dir} stands
#                 for this file's directory
#   host          only local so far
#   finishes_run  the run is complete when every such role has exited 0 (default false)
#   required      its death before then fails the run (default true)
roles:
  logger:       {command: mrlc_logger,       args: [], host: local, finishes_run: true}
  learner:      {command: mrlc_learner,      args: [], host: local, finishes_run: true}
  force_sensor: {command: mrlc_force_sensor, args: [], host: local}
  servo:        {command: mrlc_servo,        args: [], host: local}
  plant:        {command: mrlc_plant,        args: [], host: local}
