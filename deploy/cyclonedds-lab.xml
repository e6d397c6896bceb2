<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS configuration of the IVES lab on one host (deploy/ives-lab):
  loopback only, no multicast, unicast discovery over a range of participant
  indices (docs/architecture.md, "Discovery without multicast").
  IVES_DDS_MAX_PARTICIPANT_INDEX is set by the launcher from the number of
  processes it starts; the default fits the six lab processes plus spares.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>${IVES_DDS_MAX_PARTICIPANT_INDEX:-9}</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
