# A load-case study. Written by `stewie init study`; it runs as it is: `stewie run FILE`.
# Every key is listed in docs/reference.md; the README explains the report and its margins.
study: my-study
robot: ROBOT                       # `stewie` (the reference robot) or your robot file, relative to this file
factor_of_safety: 1.5              # margin = allowable / (1.5 x applied) - 1, for every case below
cases:
  # On the pad: 1 g down, a 2 kg payload at the plate's centre, the plate level.
  - name: pad
    type: quasi_static
    load_factor_g: [0, 0, -1]      # apparent gravity in the base frame, in g
    payload_kg: 2.0

  # Boost: the rocket accelerates at 11 g, so the apparent load is 12 g along -z.
  - name: boost-12g
    type: quasi_static
    load_factor_g: [0, 0, -12]
    payload_kg: 2.0

  # A sideways load with the plate tilted: the servos share it unevenly.
  - name: lateral-5g-tilted
    type: quasi_static
    load_factor_g: [5, 0, -1]
    payload_kg: 2.0
    pose: {roll_deg: 5, pitch_deg: 0, heave_mm: 0}

  # The same boost on the servos' own stiffness: how far the plate sags.
  - name: boost-12g-compliant
    type: quasi_static
    load_factor_g: [0, 0, -12]
    payload_kg: 2.0
    compliant: true

  # The mechanism's modes on the pad, against a band to keep clear of.
  - name: modes-pad
    type: modal
    payload_kg: 2.0
    count: 6
    avoid_band_Hz: [70, 100]
