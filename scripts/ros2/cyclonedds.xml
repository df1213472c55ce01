<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS for a robot and rhcd on the same host. The robot scripts here
  point CYCLONEDDS_URI at this file unless it is already set.

  Why: Cyclone discovers peers by multicast and by default picks one network
  interface, ignoring the loopback when another exists. On many hosts (and CI
  containers) the loopback interface has no MULTICAST flag, so two
  participants on 127.0.0.1 would never see each other. This config binds to
  "lo", turns multicast off, and discovers by unicast to 127.0.0.1: Cyclone
  then probes the unicast discovery ports of participant indices 0..30 there,
  which is where RustDDS (rhcd) and any other Cyclone process listen.
  ParticipantIndex "auto" gives each local participant its own index (and so
  its own ports) up to MaxAutoParticipantIndex.

  For a robot on another host, replace "lo" by that host's interface and the
  peer by rhcd's address (docs/ros2.md, "Reaching a robot on another host").
-->
<CycloneDDS>
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
