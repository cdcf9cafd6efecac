<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 XML profiles of the MRLC components.

  Loaded by mrlc::dds::Participant through
  DomainParticipantFactory::load_XML_profiles_file(); endpoints are created with
  create_datawriter_with_profile / create_datareader_with_profile using the
  names below. Naming: <class>_writer / <class>_reader, where <class> is one of

    lockstep     per-step samples of the closed loop (JointState, PlantState,
                 ForceMeasurement, ServoCommand): RELIABLE, VOLATILE,
                 KEEP_LAST 2048. Keep-last (not keep-all) so that a slow
                 reader (a tool) can never block the control loop; 2048 is
                 more than a trial's N + 1 = 721 samples. The readers are the
                 servo and the plant (and tools): force sensor, learner and
                 logger read the trace topics.
                 No deadline in the profile: the loop runs in simulated
                 lockstep time, and the learner's pause between trials would
                 count as misses (realtime mode sets one in code).
                 Components must still wait until all their endpoints are
                 matched (mrlc::dds::require_matched) before reporting READY.
    lockstep_be  the same with BEST_EFFORT (benchmark / optional logger taps).
    feedforward  the learned profile m_k (FeedforwardProfile, one per trial):
                 RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, so a component that
                 joins (or restarts) late still receives the current profile.
                 Both sides must be TRANSIENT_LOCAL: a VOLATILE reader would
                 not request the historical sample.
    control      trial events (TrialControl, TrialSummary): RELIABLE, VOLATILE,
                 KEEP_LAST 32 (bursty, low rate, nothing may be lost).
    trace        a trial's per-step signals in chunks of 128 steps (PlantTrace,
                 ForceTrace), read by the force sensor (plant_trace), the learner
                 and the logger instead of the lockstep topics: RELIABLE, VOLATILE, KEEP_LAST 64 (9 trials of
                 720 steps; the learner keeps one trial in flight).
    status       ComponentStatus heartbeats, one topic per component:
                 BEST_EFFORT, KEEP_LAST 1, DEADLINE 1 s (heartbeats every
                 250 ms; a missed deadline means the component is stuck).

  Data-sharing (zero-copy delivery between processes of one host) is OFF on
  every reliable profile and AUTOMATIC only on lockstep_be. Measured with Fast
  DDS 2.9 on this design: with data-sharing, a VOLATILE reliable reader can
  miss the first sample a writer sends right after the writer has seen the
  match, presumably because the reader only reads the writer's pool from where
  it stands when the reader side matches (1-2 losses in 10 runs of the
  tests/dds joint_state exchange; 0 in 30 with data-sharing OFF, where the
  RTPS reliability protocol over SHM or UDP recovers that sample).
  Nor did data-sharing lower the reliable round trip (dds_pingpong, 12 B,
  loaded 2-CPU host: median 92-132 us with it, 84-89 us without); it does
  halve the best-effort one (39-50 us vs 84-97 us), hence AUTOMATIC on
  lockstep_be only. To turn it on for reliable topics, the
  components must first prove that every reader matched (READY handshake).
  Data-sharing must never be used with keyed types in Fast DDS 2.9; the MRLC
  types have no key. fastddsgen 2.3 reports types with strings (TrialControl,
  ComponentStatus) as unbounded, so data-sharing could not apply to them.

  Resource limits are explicit (max_samples = depth, one instance: the types
  are unkeyed) so memory is bounded and a data-sharing reader's history is
  smaller than the writer pool (otherwise Fast DDS warns).

  Element names follow the Fast DDS 2.x XML schema (camelCase QoS tags:
  historyQos, resourceLimitsQos, historyMemoryPolicy, publishMode, ...).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <profiles>

        <!-- ============================ participant ============================ -->
        <participant profile_name="mrlc_participant" is_default_profile="true">
            <rtps>
                <name>mrlc</name> <!-- replaced by the component role at run time -->
                <builtin>
                    <discovery_config>
                        <!-- A participant silent for 5 s is dropped (Fast DDS default 20 s). The MRLC roles set their own
                             lease from their pause tolerance (the roles' pause-tolerance-s option, default 20 s, see
                             components/common/include/mrlc/component.h); this one is for tools (mrlc_topic). -->
                        <leaseDuration>
                            <sec>5</sec>
                        </leaseDuration>
                        <leaseAnnouncement>
                            <sec>1</sec>
                        </leaseAnnouncement>
                    </discovery_config>
                </builtin>
                <!-- Default builtin transports: UDPv4 + shared memory. -->
            </rtps>
        </participant>

        <!-- ============================= lockstep ============================= -->
        <data_writer profile_name="lockstep_writer">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>2048</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>2048</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>2048</max_samples_per_instance>
                    <allocated_samples>64</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                    <max_blocking_time>
                        <sec>0</sec>
                        <nanosec>100000000</nanosec>
                    </max_blocking_time>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <publishMode>
                    <kind>SYNCHRONOUS</kind>
                </publishMode>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <!-- A heartbeat every 10 ms instead of the default 3 s: a lost UDP packet of the closed loop
                 stalls the next step until the reader learns of the gap from a heartbeat, so each loss
                 cost up to 3 s (between hosts, 10% loss: 5 trials did not finish in 300 s; without
                 injected loss the logger once gave up a trial whose last samples were repaired too late).
                 tests/e2e/hosts_test.sh loss. -->
            <times>
                <heartbeatPeriod>
                    <sec>0</sec>
                    <nanosec>10000000</nanosec>
                </heartbeatPeriod>
            </times>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_writer>

        <data_reader profile_name="lockstep_reader">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>2048</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>2048</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>2048</max_samples_per_instance>
                    <allocated_samples>64</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_reader>

        <!-- =========================== lockstep_be ============================ -->
        <data_writer profile_name="lockstep_be_writer">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>32</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>32</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>32</max_samples_per_instance>
                    <allocated_samples>32</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>BEST_EFFORT</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <publishMode>
                    <kind>SYNCHRONOUS</kind>
                </publishMode>
                <data_sharing>
                    <kind>AUTOMATIC</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_writer>

        <data_reader profile_name="lockstep_be_reader">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>32</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>32</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>32</max_samples_per_instance>
                    <allocated_samples>32</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>BEST_EFFORT</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <data_sharing>
                    <kind>AUTOMATIC</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_reader>

        <!-- ============================ feedforward =========================== -->
        <data_writer profile_name="feedforward_writer">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>1</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>1</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>1</max_samples_per_instance>
                    <allocated_samples>1</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                    <max_blocking_time>
                        <sec>1</sec>
                    </max_blocking_time>
                </reliability>
                <durability>
                    <kind>TRANSIENT_LOCAL</kind>
                </durability>
                <publishMode>
                    <kind>SYNCHRONOUS</kind>
                </publishMode>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <!-- A heartbeat every 100 ms instead of the default 3 s: a reliable sample that needs a repair,
                 and the final wait for acknowledgments, take that long at most. -->
            <times>
                <heartbeatPeriod>
                    <sec>0</sec>
                    <nanosec>100000000</nanosec>
                </heartbeatPeriod>
            </times>
            <!-- The type is bounded, so Fast DDS preallocates the bound
                 (MAX_TRIAL_STEPS, 196 KB) per history slot. -->
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_writer>

        <data_reader profile_name="feedforward_reader">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>1</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>1</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>1</max_samples_per_instance>
                    <allocated_samples>1</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                </reliability>
                <durability>
                    <kind>TRANSIENT_LOCAL</kind>
                </durability>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_reader>

        <!-- ============================== control ============================= -->
        <data_writer profile_name="control_writer">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>32</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>32</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>32</max_samples_per_instance>
                    <allocated_samples>32</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <!-- A heartbeat every 100 ms instead of the default 3 s: a reliable sample that needs a repair,
                 and the final wait for acknowledgments, take that long at most. -->
            <times>
                <heartbeatPeriod>
                    <sec>0</sec>
                    <nanosec>100000000</nanosec>
                </heartbeatPeriod>
            </times>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_writer>

        <data_reader profile_name="control_reader">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>32</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>32</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>32</max_samples_per_instance>
                    <allocated_samples>32</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_reader>

        <!-- =============================== trace ============================== -->
        <data_writer profile_name="trace_writer">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>64</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>64</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>64</max_samples_per_instance>
                    <allocated_samples>8</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                    <max_blocking_time>
                        <sec>0</sec>
                        <nanosec>100000000</nanosec>
                    </max_blocking_time>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <publishMode>
                    <kind>SYNCHRONOUS</kind>
                </publishMode>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <!-- 10 ms, as on lockstep: a lost fragment of a chunk delays the end of the trial by one
                 heartbeat period at most. -->
            <times>
                <heartbeatPeriod>
                    <sec>0</sec>
                    <nanosec>10000000</nanosec>
                </heartbeatPeriod>
            </times>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_writer>

        <data_reader profile_name="trace_reader">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>64</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>64</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>64</max_samples_per_instance>
                    <allocated_samples>8</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>RELIABLE</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_reader>

        <!-- ============================== status ============================== -->
        <data_writer profile_name="status_writer">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>1</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>1</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>1</max_samples_per_instance>
                    <allocated_samples>1</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>BEST_EFFORT</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <!-- Offered deadline must be <= the requested one of readers. -->
                <deadline>
                    <period>
                        <sec>1</sec>
                    </period>
                </deadline>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_writer>

        <data_reader profile_name="status_reader">
            <topic>
                <historyQos>
                    <kind>KEEP_LAST</kind>
                    <depth>1</depth>
                </historyQos>
                <resourceLimitsQos>
                    <max_samples>1</max_samples>
                    <max_instances>1</max_instances>
                    <max_samples_per_instance>1</max_samples_per_instance>
                    <allocated_samples>1</allocated_samples>
                </resourceLimitsQos>
            </topic>
            <qos>
                <reliability>
                    <kind>BEST_EFFORT</kind>
                </reliability>
                <durability>
                    <kind>VOLATILE</kind>
                </durability>
                <deadline>
                    <period>
                        <sec>1</sec>
                    </period>
                </deadline>
                <data_sharing>
                    <kind>OFF</kind>
                </data_sharing>
            </qos>
            <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
        </data_reader>

    </profiles>
</dds>
