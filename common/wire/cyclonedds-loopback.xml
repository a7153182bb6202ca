<?xml version="1.0" encoding="UTF-8" ?>
<!-- Vigil's default Cyclone DDS configuration: loopback only, no multicast, unicast discovery
     to 127.0.0.1 with an automatically chosen participant index. Applied by vigil-controller,
     vigil-watchdog and every test unless CYCLONEDDS_URI is set or --dds-config FILE is given.
     docs/link.md explains each element and how to run on two machines. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
