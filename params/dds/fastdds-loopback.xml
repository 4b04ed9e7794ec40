<?xml version="1.0" encoding="UTF-8"?>
<!-- A Fast DDS 2.x participant profile that joins the vpsc graph on one machine (the graph runs with
     params/dds/loopback.xml: loopback only, multicast off, unicast discovery). Fast DDS's defaults (multicast
     discovery on every interface) find nobody there. Use it with
       FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/params/dds/fastdds-loopback.xml   (the default profile below), or
       DomainParticipantFactory::load_XML_profiles_file + create_participant_with_profile(domain, "vpsc_loopback").
     The test tests/integration/fastdds_interop.sh joins the graph with exactly this file.
     docs/interoperability.md says what else a Fast DDS or ROS 2 user needs (types, QoS, topic names). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>vpsc_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- The graph's participants take participant indices 0..40 (MaxAutoParticipantIndex in loopback.xml):
             send discovery to the well-known ports of all of them. -->
        <maxInitialPeersRange>41</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="vpsc_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>vpsc_loopback_udp</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
