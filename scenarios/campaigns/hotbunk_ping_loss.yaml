# The field-trial question as a campaign (docs/SWEEP.md): how often does the
# relief vehicle complete the acoustic handshake, against its DAT ping
# period (the field trial's DAT pings crowded out the SV's ACK,
# scenarios/hotbunk_contention.yaml) and the channel's excess loss (the
# default modem's calibration, 50.4 dB, docs/MODEL.md; more loss = a
# noisier, more lossy sea). 20 seeds per cell: the seed drives fading, bit
# errors and DAT noise (the same seeds in every cell).
#   build/bin/shoal sweep scenarios/campaigns/hotbunk_ping_loss.yaml
name: hotbunk_ping_loss
description: Hot-bunking success against DAT ping period x excess loss, 20 seeds per cell.
scenario: ../hotbunk.yaml
seeds: 20
set:
  duration_s: 1000              # room for the RV's handshake retries before the verdict
parameters:
  - path: vehicles[rv].controller.dat_ping_period_s
    name: dat_ping_period_s
    values: [2, 2.5, 3, 5]
  - path: acoustics.excess_loss_db
    name: excess_loss_db
    values: [50.4, 76, 82]
# A success: the handshake done and the RV sampling (the other assertions
# follow from these or are the SV's side).
success: [handshake completed (ACK at the RV), RV sampling (Done)]
metrics:
  - {name: handshake_s, event: {vehicle: rv, match: event=ACK_RECEIVED}}
  - {name: terminal_homing_s, event: {vehicle: rv, match: phase=TERMINAL_HOMING}}
