<?xml version="1.0" encoding="UTF-8"?>
<!-- Two machines (the input PC and the solver laptop), multicast off: each host pins the interface it uses
     by address and lists both hosts as unicast peers. The addresses come from the environment (Cyclone
     expands ${...}), so both hosts use this same file:
       VPSC_DDS_SELF=<this host's address on the link>  VPSC_DDS_PEER=<the other host's address>
       CYCLONEDDS_URI=file://$PWD/params/dds/two-hosts.xml
     launch-scripts/solver-host.sh and input-host.sh set CYCLONEDDS_URI and check both variables.
     Why each setting (docs/deployment.md#two-machines-paramsddstwo-hostsxml-solver-hostsh-input-hostsh):
     - NetworkInterface by address: a laptop has several (Wi-Fi, VPN, Docker, Hyper-V/WSL); Cyclone would
       pick one itself, often the wrong one.
     - AllowMulticast false + Peers: Wi-Fi and many switches lose or block multicast bursts; unicast
       discovery to a known peer works everywhere.
     - ParticipantIndex auto: without multicast, participants are found on the unicast ports of participant
       indices 0..MaxAutoParticipantIndex; 0.10.2's default ("none") finds nobody.
     - MaxAutoParticipantIndex 20: above the number of DDS processes on one host (the solver host runs six,
       plus a recorder and a monitor).
     - SocketReceiveBufferSize: a burst of samples at 1 kHz is not lost in the kernel's default buffer.
     - ReceiveBufferSize 256 KiB: Cyclone's own receive buffer, as in loopback.xml (which says why): the
       default 1 MiB is filled so slowly that memory grows through a 10-minute soak (by extrapolation, for
       half an hour or more). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="${VPSC_DDS_SELF}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- The address announced to the peer: this host's own unless VPSC_DDS_ADVERTISE says otherwise (a NAT,
           or the impairment relay of launch-scripts/bench-two-hosts.sh). -->
      <ExternalNetworkAddress>${VPSC_DDS_ADVERTISE:-auto}</ExternalNetworkAddress>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${VPSC_DDS_SELF}"/>
        <Peer address="${VPSC_DDS_PEER}"/>
      </Peers>
    </Discovery>
    <Sizing>
      <ReceiveBufferSize>256KiB</ReceiveBufferSize>
    </Sizing>
    <Internal>
      <SocketReceiveBufferSize min="1MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
