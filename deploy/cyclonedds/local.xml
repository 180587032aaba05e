<?xml version="1.0" encoding="UTF-8"?>
<!-- All AMA processes on one host, over loopback only (no multicast, nothing leaves the machine).
     Use with: CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/local.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Announce this participant every 250 ms (Cyclone's default is 30 s): after a link cut longer
           than the lease (10 s), the hosts find each other again within a fraction of a second of
           the link coming back (docs/wire.md, "Link cuts"). -->
      <SPDPInterval>250ms</SPDPInterval>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
