# Fault: the RV DAT is dead until 450 s. Homing gets no fix, times out, the RV surfaces for a GPS fix and retries; the DAT is back and the mission succeeds.
# Variant of hotbunk.yaml; see that file for the mission.
name: hotbunk_rv_dat_dead
description: "Fault: the RV DAT is dead until 450 s. Homing gets no fix, times out, the RV surfaces for a GPS fix and retries; the DAT is back and the mission succeeds."
tags: [fast]
seed: 42
duration_s: 1400
window_s: 0.2
substep_s: 0.02
world:
  origin_lat_deg: 36.8
  origin_lon_deg: -121.9
  seabed_depth_m: 200
acoustics:
  max_range_m: 2500
vehicles:
  - name: sv
    model: ../vehicle/models/tethys.yaml
    initial: {lat_deg: 36.8, lon_deg: -121.9, depth_m: 20, yaw_deg: 90}
    modem: {address: 1}
    controller: {mission: hotbunk_sv, partner_address: 2, depth_m: 20, station_mode: drift}
  - name: rv
    model: ../vehicle/models/tethys.yaml
    initial: {lat_deg: 36.7955, lon_deg: -121.9, depth_m: 0, yaw_deg: 0}
    modem: {address: 2}
    controller:
      mission: hotbunk_rv
      partner_address: 1
      waypoint: {lat_deg: 36.7977, lon_deg: -121.9}
      depth_m: 20
      fast_speed_mps: 1.2
      slow_speed_mps: 0.8
      r1_m: 100
      r2_m: 25
      dat_ping_period_s: 10
      ack_timeout_s: 30
      handshake_retries: 3
faults:
  - {at_s: 0, vehicle: rv, kind: dat_off}
  - {at_s: 450, vehicle: rv, kind: dat_on}
assertions:
  - {name: homing timed out without fixes, kind: event, vehicle: rv, match: event=DAT_LOST}
  - {name: surfaced for a GPS fix, kind: event, vehicle: rv, match: phase=SURFACE_FOR_FIX}
  - {name: retry succeeded (ACK), kind: event, vehicle: rv, match: event=ACK_RECEIVED, before_s: 1350}
  - {name: success radius 20 m reached, kind: range_below, vehicle: rv, other: sv, value: 20}
  - {name: SV at the surface, kind: final_depth, vehicle: sv, max: 1.0}
