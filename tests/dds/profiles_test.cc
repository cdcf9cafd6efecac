// profiles_test.cc (dds_profiles_test) -- config/dds_profiles.xml is accepted
// and means what it says.
//
//   dds_profiles_test --domain D --profiles F
//
// * loads the XML (twice: a second Participant loads it again) with the Fast
//   DDS log at Warning verbosity; any error or warning fails the test;
// * reads every data_writer / data_reader profile back and checks the QoS
//   that the design relies on (so a misspelt element that Fast DDS silently
//   ignored would be caught);
// * for every topic class, creates a writer in one participant and a reader
//   in another (same process), waits for the match and passes one sample;
// * checks that an unknown profile name throws and that a FeedforwardProfile
//   longer than the IDL bound is refused by write() (both log a Fast DDS
//   error, so they run after the log check).
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>

#include <CLI/CLI.hpp>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <mrlc/dds/participant.h>
#include <mrlc/dds/topics.h>
#include <mrlc/dds/trace.h>
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>

#include "test_util.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

struct Expect {
  const char* profile_class;
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  std::int32_t depth;
  std::int32_t deadline_s;  // -1: infinite
  fdds::DataSharingKind data_sharing;
};

const Expect kExpected[] = {
    {"lockstep", fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 2048, -1, fdds::OFF},
    {"lockstep_be", fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 32, -1, fdds::AUTO},
    {"feedforward", fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1, -1, fdds::OFF},
    {"control", fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 32, -1, fdds::OFF},
    {"trace", fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 64, -1, fdds::OFF},
    {"status", fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, 1, fdds::OFF},
};

template <class Qos>
void check_qos(const Qos& q, const Expect& e, const std::string& name) {
  MRLC_CHECK(q.reliability().kind == e.reliability, name + ": reliability");
  MRLC_CHECK(q.durability().kind == e.durability, name + ": durability");
  MRLC_CHECK(q.history().kind == fdds::KEEP_LAST_HISTORY_QOS, name + ": history kind");
  MRLC_CHECK(q.history().depth == e.depth, name + ": depth " + std::to_string(q.history().depth));
  if (e.deadline_s < 0) {
    MRLC_CHECK(q.deadline().period.is_infinite(), name + ": deadline should be infinite");
  } else {
    MRLC_CHECK(q.deadline().period.seconds == e.deadline_s && q.deadline().period.nanosec == 0, name + ": deadline");
  }
  MRLC_CHECK(q.resource_limits().max_samples == e.depth && q.resource_limits().max_samples_per_instance == e.depth &&
                 q.resource_limits().max_instances == 1,
             name + ": resource limits");
  MRLC_CHECK(q.data_sharing().kind() == e.data_sharing, name + ": data-sharing kind");
  MRLC_CHECK(q.endpoint().history_memory_policy == eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE,
             name + ": history memory policy");
}

/// Writer in `a`, reader in `b`, on `topic`, one sample through.
template <class PubSubT>
void roundtrip(mrlc::dds::Participant& a, mrlc::dds::Participant& b, const std::string& topic,
               const mrlc::dds::TopicSpec& spec, typename PubSubT::type sample) {
  using Sample = typename PubSubT::type;
  std::mutex m;
  std::condition_variable cv;
  int received = 0;
  bool equal = false;
  auto r =
      b.create_reader<PubSubT>(topic, std::string(spec.reader_profile), [&](const Sample& s, const fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        ++received;
        equal = (s == sample);
        cv.notify_all();
      });
  auto w = a.create_writer<PubSubT>(topic, std::string(spec.writer_profile));
  mrlc::dds::require_matched({&w, &r}, 10s);
  MRLC_CHECK(w.write(sample), topic + ": write");
  std::unique_lock<std::mutex> lock(m);
  MRLC_CHECK(cv.wait_for(lock, 5s, [&] { return received > 0; }), topic + ": nothing received");
  MRLC_CHECK(equal, topic + ": sample differs");
  std::printf("  %-36s %-20s -> %-20s ok\n", topic.c_str(), std::string(spec.writer_profile).c_str(),
              std::string(spec.reader_profile).c_str());
}

int run(std::uint32_t domain, const std::string& profiles) {
  mrlc::dds::ParticipantOptions oa;
  oa.domain_id = domain;
  oa.profiles_file = profiles;
  oa.name = "test_profiles_a";
  oa.type_object_registrars = {&registermrlcTypes};
  mrlc::dds::Participant a(oa);
  mrlc::dds::ParticipantOptions ob = oa;  // loads the same file a second time
  ob.name = "test_profiles_b";
  mrlc::dds::Participant b(ob);

  // Participant profile.
  {
    fdds::DomainParticipantQos q;
    MRLC_CHECK(a.native()->get_qos(q) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK, "get_qos");
    MRLC_CHECK(q.wire_protocol().builtin.discovery_config.leaseDuration.seconds == 5, "participant leaseDuration");
    MRLC_CHECK(q.name().to_string() == "test_profiles_a", "participant name");
  }

  // Endpoint profiles read back.
  for (const Expect& e : kExpected) {
    const std::string wname = std::string(e.profile_class) + "_writer";
    const std::string rname = std::string(e.profile_class) + "_reader";
    fdds::DataWriterQos wq;
    fdds::DataReaderQos rq;
    MRLC_CHECK(a.publisher()->get_datawriter_qos_from_profile(wname, wq) ==
                   eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK,
               "missing profile " + wname);
    MRLC_CHECK(a.subscriber()->get_datareader_qos_from_profile(rname, rq) ==
                   eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK,
               "missing profile " + rname);
    check_qos(wq, e, wname);
    check_qos(rq, e, rname);
  }
  std::printf("profiles: QoS read back as expected\n");

  // One writer/reader pair per topic class, with the real types.
  using namespace mrlc::dds::topics;
  const std::uint32_t robot = 3;

  mrlc::msg::JointState js;
  js.robot_id(robot);
  js.step(1);
  js.position({1, 2, 3});
  roundtrip<mrlc::msg::JointStatePubSubType>(a, b, mrlc::dds::topic_name(robot, kJointState), kJointState, js);

  mrlc::msg::PlantState ps;
  ps.robot_id(robot);
  ps.sim_time(0.25);
  ps.x()[5] = -1.5;
  roundtrip<mrlc::msg::PlantStatePubSubType>(a, b, mrlc::dds::topic_name(robot, kPlantState), kPlantState, ps);

  mrlc::msg::ForceMeasurement fm;
  fm.robot_id(robot);
  fm.force({0.5, -0.5, 9.81});
  roundtrip<mrlc::msg::ForceMeasurementPubSubType>(a, b, mrlc::dds::topic_name(robot, kForce), kForce, fm);

  mrlc::msg::ServoCommand sc;
  sc.robot_id(robot);
  sc.command({1, 1, 1});
  sc.feedforward({0.1, 0.2, 0.3});
  roundtrip<mrlc::msg::ServoCommandPubSubType>(a, b, mrlc::dds::topic_name(robot, kServoCommand), kServoCommand, sc);

  // A full trace chunk (the largest one, 21.6 kB).
  mrlc::msg::PlantTrace pt;
  mrlc::dds::start_chunk(pt, robot, 4, 128);
  for (int j = 0; j < mrlc::dds::kTraceChunkSteps; ++j) {
    mrlc::dds::append_state(pt, mrlc::Vec6::Constant(j), mrlc::Vec6::Constant(-j), mrlc::Vec3::Constant(j));
    mrlc::dds::append_command(pt, mrlc::Vec3::Constant(2 * j), mrlc::Vec3::Constant(0.5 * j), j % 2 == 0);
  }
  roundtrip<mrlc::msg::PlantTracePubSubType>(a, b, mrlc::dds::topic_name(robot, kPlantTrace), kPlantTrace, pt);

  mrlc::msg::ForceTrace ft;
  mrlc::dds::start_chunk(ft, robot, 4, 0);
  for (int j = 0; j < mrlc::dds::kTraceChunkSteps; ++j) mrlc::dds::append_force(ft, mrlc::Vec3::Constant(j));
  roundtrip<mrlc::msg::ForceTracePubSubType>(a, b, mrlc::dds::topic_name(robot, kForceTrace), kForceTrace, ft);

  mrlc::msg::FeedforwardProfile ff;
  ff.robot_id(robot);
  ff.trial(4);
  ff.m().resize(3 * 720);
  ff.m()[3 * 719 + 2] = 9;
  roundtrip<mrlc::msg::FeedforwardProfilePubSubType>(a, b, mrlc::dds::topic_name(robot, kFeedforward), kFeedforward,
                                                     ff);

  mrlc::msg::TrialControl tc;
  tc.robot_id(robot);
  tc.trial(4);
  tc.command(mrlc::msg::TRIAL_ABORT);
  tc.num_steps(720);
  tc.reason("contact force limit");
  roundtrip<mrlc::msg::TrialControlPubSubType>(a, b, mrlc::dds::topic_name(robot, kTrialControl), kTrialControl, tc);

  mrlc::msg::TrialSummary ts;
  ts.robot_id(robot);
  ts.w_inf({0.01, 0.02, 0.03});
  ts.contact_first_step(-1);
  ts.contact_last_step(-1);
  roundtrip<mrlc::msg::TrialSummaryPubSubType>(a, b, mrlc::dds::topic_name(robot, kTrialSummary), kTrialSummary, ts);

  mrlc::msg::ComponentStatus cs;
  cs.robot_id(robot);
  cs.role("servo");
  cs.state(mrlc::msg::COMPONENT_RUNNING);
  cs.heartbeat_seq(42);
  cs.samples_rejected(1);
  roundtrip<mrlc::msg::ComponentStatusPubSubType>(a, b, mrlc::dds::status_topic_name(robot, "servo"), kStatus, cs);

  MRLC_CHECK(mrlc::dds::topic_name(0, kJointState) == "mrlc/robot0/joint_state", "topic_name");
  MRLC_CHECK(mrlc::dds::status_topic_name(12, "plant") == "mrlc/robot12/status/plant", "status_topic_name");

  // Everything so far must have been silent in the Fast DDS log.
  const int issues = mrlc::test::LogCounter::count();
  MRLC_CHECK(issues == 0, "Fast DDS logged " + std::to_string(issues) + " error(s)/warning(s)");
  std::printf("profiles: no Fast DDS error or warning logged\n");

  // A profile name that does not exist must throw, naming the profile
  // (Fast DDS logs an error for it, which is expected here).
  bool threw = false;
  try {
    auto w = a.create_writer<mrlc::msg::JointStatePubSubType>("mrlc/robot3/nonexistent", "no_such_profile");
  } catch (const mrlc::dds::DdsError& e) {
    threw = std::string(e.what()).find("no_such_profile") != std::string::npos;
  }
  MRLC_CHECK(threw, "unknown profile did not throw a DdsError naming it");

  // A FeedforwardProfile longer than the IDL bound is refused by write().
  {
    auto w = a.create_writer<mrlc::msg::FeedforwardProfilePubSubType>(
        mrlc::dds::topic_name(robot, "feedforward_too_long"), std::string(kFeedforward.writer_profile));
    mrlc::msg::FeedforwardProfile too_long;
    too_long.m().resize(3 * mrlc::msg::MAX_TRIAL_STEPS + 1);
    MRLC_CHECK(!w.write(too_long), "write() accepted N > MAX_TRIAL_STEPS");
    mrlc::msg::FeedforwardProfile longest;
    longest.m().resize(3 * mrlc::msg::MAX_TRIAL_STEPS);
    MRLC_CHECK(w.write(longest), "write() refused N == MAX_TRIAL_STEPS");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // keep order with stderr in ctest logs
  std::uint32_t domain = 201;
  std::string profiles = mrlc::dds::default_profiles_file();
  CLI::App app{"Fast DDS XML profile test"};
  app.add_option("--domain", domain, "private DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", profiles, "Fast DDS XML profiles file");
  CLI11_PARSE(app, argc, argv);

  mrlc::test::LogCounter::install();
  try {
    const int rc = run(domain, profiles);
    std::printf("PASS\n");
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL: %s\n", e.what());
    return 1;
  }
}
