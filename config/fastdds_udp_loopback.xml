<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile: every participant talks UDPv4 over the loopback interface only, without the
  shared-memory transport. Use it for graphs on one machine where a node may be killed (SIGKILL,
  the OOM killer, a crash):

    export FASTDDS_DEFAULT_PROFILES_FILE=$PWD/config/fastdds_udp_loopback.xml
    unset ROS_AUTOMATIC_DISCOVERY_RANGE   # LOCALHOST makes rmw_fastrtps add shared memory back

  Why (docs/performance.md, run Z; tools/dds_kill_probe.py): with Fast DDS 3.2.3's
  shared-memory transport, a process killed while it writes into another participant's port can
  leave that port's lock held; every later write into that port by any process then waits 1 s
  (the lock's timeout) with the GIL held, freezing the writing node, and the port's owner may
  stop receiving from new writers altogether. UDP has no such shared state.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="softinduct_udp_loopback" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
