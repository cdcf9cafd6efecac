#!/usr/bin/env bash
# The logger role of recording_test.sh's run (its deployment's logger command): holds the run until the
# recorder's readers have matched the run's writers, then becomes the logger (exec, same pid).
#
# The run starts trial 0 once every role says READY, the logger too; mrlc_topic record is not a role and the
# run does not wait for it. Its readers are volatile, as the run's trace, lockstep and control writers are:
# a writer sends a reader only what it writes after their match. The recorder matches a writer after it has
# discovered the writer's participant and its endpoints; under load that discovery of one participant can
# take longer than a 5-trial lockstep run (measured: the plant's topics matched 2-3 s late, or not before
# the run ended, at a load average of 4), so the recorder got 0 samples of them. Holding the logger, and so
# trial 0, until the recorder says "matched TOPIC" for every topic (mrlc_topic record prints it) leaves it
# nothing to miss.
#
# Environment: MRLC_GATE_LOG (the recorder's stderr), MRLC_GATE_TOPICS (space-separated topic names),
# MRLC_GATE_EXEC (mrlc_logger), MRLC_GATE_TIMEOUT_S (default 15: then the logger starts all the same, and
# the test sees the late topics). The learner waits --peer-timeout-s (20 s) for the logger.
set -uo pipefail
deadline=$(( $(date +%s) + ${MRLC_GATE_TIMEOUT_S:-15} ))
for topic in $MRLC_GATE_TOPICS; do
  until grep -q "^mrlc_topic: matched $topic (" "$MRLC_GATE_LOG" 2>/dev/null; do
    if [ "$(date +%s)" -ge "$deadline" ]; then
      echo "recording_gate: the recorder has not matched $topic; starting the logger all the same" >&2
      break 2
    fi
    sleep 0.05
  done
done
exec "$MRLC_GATE_EXEC" "$@"
