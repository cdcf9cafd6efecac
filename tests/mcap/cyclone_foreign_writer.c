/* mrlc_cyclone_foreign_writer: a foreign program on the domain, written with Eclipse Cyclone DDS (C API) and
 * a type of its own (tests/mcap/foreign.idl, foreign::robot::Pose), so that mrlc_topic record is shown to
 * record what it did not make: the test decodes the recording with Foxglove's libraries and compares.
 *
 *   mrlc_cyclone_foreign_writer [-d DOMAIN] [-n COUNT] [-p PERIOD_MS] [-w WAIT_S]
 *
 * Waits up to WAIT_S (default 10) for a reader to match on topic "foreign/pose", then writes COUNT (default
 * 50) samples, one every PERIOD_MS (default 10), RELIABLE, KEEP_ALL, and prints each on stdout as the JSON
 * object Foxglove's decoder makes of it (doubles as %.17g, which reads back to the same double). Exit
 * status: 0 done, 1 no reader matched or a DDS error, 2 usage. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dds/dds.h"
#include "foreign.h"

int main(int argc, char** argv) {
  long domain = 0, count = 50, period_ms = 10, wait_s = 10;
  for (int opt; (opt = getopt(argc, argv, "d:n:p:w:")) != -1;) {
    switch (opt) {
      case 'd': domain = strtol(optarg, NULL, 10); break;
      case 'n': count = strtol(optarg, NULL, 10); break;
      case 'p': period_ms = strtol(optarg, NULL, 10); break;
      case 'w': wait_s = strtol(optarg, NULL, 10); break;
      default: fprintf(stderr, "usage: %s [-d DOMAIN] [-n COUNT] [-p PERIOD_MS] [-w WAIT_S]\n", argv[0]); return 2;
    }
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) return 1;
  const dds_entity_t topic = dds_create_topic(participant, &foreign_robot_Pose_desc, "foreign/pose", NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || writer < 0) return 1;

  dds_publication_matched_status_t matched = {0};
  for (long i = 0; i < wait_s * 100 && matched.current_count == 0; ++i) {
    dds_get_publication_matched_status(writer, &matched);
    if (matched.current_count == 0) dds_sleepfor(DDS_MSECS(10));
  }
  if (matched.current_count == 0) {
    fprintf(stderr, "foreign/pose: no reader matched in %ld s\n", wait_s);
    dds_delete(participant);
    return 1;
  }
  fprintf(stderr, "foreign/pose: %" PRIu32 " reader(s) matched\n", matched.current_count);
  dds_sleepfor(DDS_MSECS(200));  /* let the reader's side of the match settle */

  for (long i = 0; i < count; ++i) {
    foreign_robot_Pose s;
    memset(&s, 0, sizeof s);
    double samples[16];
    s.id = (uint32_t)i;
    s.level = (int16_t)(i % 2 == 0 ? -i : i);
    for (int k = 0; k < 3; ++k) s.position[k] = 0.1 * (double)i + (double)k / 3.0;
    const uint32_t n = (uint32_t)(i % 17);
    for (uint32_t k = 0; k < n; ++k) samples[k] = (double)i * 1e-3 - (double)k * 1.5;
    s.samples._buffer = samples;
    s.samples._length = s.samples._maximum = n;
    s.samples._release = false;
    snprintf(s.label, sizeof s.label, "pose %ld", i);  /* string<32>: char[33] in Cyclone's C */
    s.valid = i % 3 != 0;
    if (dds_write(writer, &s) < 0) return 1;
    printf("{\"id\":%" PRIu32 ",\"level\":%d,\"position\":[%.17g,%.17g,%.17g],\"samples\":[", s.id, s.level,
           s.position[0], s.position[1], s.position[2]);
    for (uint32_t k = 0; k < n; ++k) printf("%s%.17g", k ? "," : "", samples[k]);
    printf("],\"label\":\"%s\",\"valid\":%s}\n", s.label, s.valid ? "true" : "false");
    dds_sleepfor(DDS_MSECS(period_ms));
  }
  fflush(stdout);
  dds_sleepfor(DDS_MSECS(500));  /* a reliable writer: time for the last acknowledgments */
  dds_delete(participant);
  return 0;
}
