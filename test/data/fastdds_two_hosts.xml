<?xml version="1.0" encoding="UTF-8" ?>
<!-- test_two_hosts.py (test/robustness/netns_rig.py). Fast DDS (2.x, rmw_fastrtps_cpp, ROS 2 Jazzy): UDPv4 only + a reliable-writer heartbeat of 0.1 s, no shared-memory transport, so two
     network namespaces of one machine ("two hosts") talk only over their veth link.
     Use: FASTRTPS_DEFAULT_PROFILES_FILE=<this file> (2.x name; FASTDDS_DEFAULT_PROFILES_FILE for 3.x).
     Equivalent without a file on Fast DDS >= 2.13: FASTDDS_BUILTIN_TRANSPORTS=UDPv4. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udpv4_only</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="two_hosts_udp_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>udpv4_only</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <!-- Reliable writers announce what they hold every 0.1 s (Fast DDS default: 3 s): after a
         cut a reader learns at once that the samples it missed are gone and delivers the new ones. -->
    <data_writer profile_name="two_hosts_fast_heartbeat" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
