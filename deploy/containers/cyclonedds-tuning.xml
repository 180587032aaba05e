<?xml version="1.0" encoding="UTF-8"?>
<!-- Discovery timing for a fleet on links that fail (merged after the unicast-peers file).
     SPDPInterval 1 s (default 30 s): every participant re-announces itself to its peers each second,
     so a link that comes back, a restarted vehicle or a restarted ground station is found again
     within about a second instead of up to 30 s.
     LeaseDuration 10 s (Cyclone's default, stated here on purpose): a peer silent for 10 s is dropped;
     a 15 s partition therefore ends in rediscovery, and a killed container's participant is gone
     10 s after its death. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Discovery>
      <SPDPInterval>1s</SPDPInterval>
      <LeaseDuration>10s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
