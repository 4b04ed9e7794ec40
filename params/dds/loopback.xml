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
    <Sizing>
      <!-- The receive buffer: Cyclone keeps each datagram in it until the samples in it are delivered and
           starts a new one when fewer than ReceiveBufferChunkSize (the default 128 KiB, above the largest
           datagram) bytes are left, so as a buffer fills, about ReceiveBufferSize - 128 KiB of it becomes
           resident. With the default 1 MiB the graph's small messages filled it so slowly (~1 kB/s) that every
           process's memory grew steadily through a 10-minute soak (by extrapolation, for half an hour or
           more); with 256 KiB it saws up and down by ~0.13 MB and stayed within 0.26 MB of its start in a
           10-minute soak. A sample larger than a buffer (the 2.8 MB 1280x720 camera image) is kept across
           several: 256 KiB holds 9 of its 14720 B datagrams each, while the minimum (just above the chunk
           size) holds one, which took 87 MB for 1280x720 images. Figures:
           docs/results/reliability.md#memory-cyclone-ddss-receive-buffers. -->
      <ReceiveBufferSize>256KiB</ReceiveBufferSize>
    </Sizing>
  </Domain>
</CycloneDDS>
