<?xml version="1.0" encoding="UTF-8"?>
<!-- One machine, loopback only: the default for the demo and the tests (nothing leaves the host, and parallel
     runs on other domains cannot see each other). Use: CYCLONEDDS_URI=file://$PWD/params/dds/loopback.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Without multicast, participants find each other by unicast on the ports of participant indices
           0..MaxAutoParticipantIndex: "auto" is required (0.10.2's default "none" finds nobody). -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
