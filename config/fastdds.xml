<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS settings for wolfhunt's graphs (run_demo.sh and the tests point
     FASTRTPS_DEFAULT_PROFILES_FILE here unless it is set already). Neither changes a QoS that
     ROS sets; both only make a small graph on one machine or a few quicker to assemble and
     to finish:
     - a new participant announces itself 40 times 50 ms apart (Fast DDS: 5 times 100 ms
       apart), then every second (3 s), so that nodes started together find each other in
       well under a second, and a late one does not wait for the next 3 s announcement. The
       2 s of announcements span a demo's start on a busy machine: with 0.5 s of them, the
       recorder, the slowest process to import, often came up after the world had stopped
       announcing itself and found it only at its next announcement, a second later (the
       demo's start: 2.8-3.1 s with 10, 2.1-2.3 s with 40);
     - a reliable writer sends a heartbeat every 50 ms (3 s), so that its readers acknowledge
       what they have within that: a node that waits at its end until its last messages are
       acknowledged (graph.support.flush_publishers) waits tens of milliseconds, not up to
       seconds, and a lost sample is repaired as quickly. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="wolfhunt_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>40</count>
              <period><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="wolfhunt_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
