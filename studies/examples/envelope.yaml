# Worst-case envelopes of STEWIE on Altair (docs/envelope.md): every servo torque, joint force
# and link stress over the plate's workspace, under every direction of a 1 to 16 g load, with
# and without the paper's 0.612 kg payload. Poses beyond the servos' +-30 deg travel are
# counted and skipped.
study: envelope
description: >
  The worst servo torque, joint force and link stress of STEWIE over a grid of plate poses
  (roll and pitch +-10 deg, heave +-7 mm), 200 load directions, load factors from 1 to 16 g,
  and no payload or the paper's 0.612 kg one.
robot: stewie
factor_of_safety: 1.5

cases:
  - name: envelope-boost
    type: envelope
    roll_deg: [-10, 10, 21]        # [min, max, steps]
    pitch_deg: [-10, 10, 21]
    heave_mm: [-7, 7, 15]
    load_factor_g: {magnitude: [1, 16, 16], directions: 200}   # 200 directions on a Fibonacci sphere
    payload_kg: [0, 0.612]         # every case with each
