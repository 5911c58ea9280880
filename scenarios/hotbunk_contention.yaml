# The field-trial failure: the RV pings its DAT every second; the pings and their replies crowd the channel and the SV ACK is lost to collisions every time. The RV aborts.
# Variant of hotbunk.yaml; see that file for the mission.
name: hotbunk_contention
description: "The field-trial failure: the RV pings its DAT every second; the pings and their replies crowd the channel and the SV ACK is lost to collisions every time. The RV aborts."
tags: [fast]
seed: 42
duration_s: 1100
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
      dat_ping_period_s: 1
      ack_timeout_s: 30
      handshake_retries: 3
assertions:
  - {name: no ACK reaches the RV, kind: no_event, vehicle: rv, match: event=ACK_RECEIVED}
  - {name: the SV did answer, kind: event, vehicle: sv, match: event=ACK_SENT}
  - {name: frames lost to collisions, kind: acoustic_stat, stat: lost_collision, min: 1}
  - {name: RV aborted the handshake, kind: event, vehicle: rv, match: "reason=handshake_failed"}
