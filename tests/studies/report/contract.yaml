# The report's contract (tests/studies/report_test.cpp): the reference study's static cases
# (quasi-static, one clearance sweep, one transient on the fast plant), small enough to run in
# each test's own process. The whole reference report is held field by field by the golden test.
study: report-contract
description: The reference study's statics, a clearance sweep and a transient, for the report tests.
robot: stewie
factor_of_safety: 1.5

cases:
  - {name: pad-1g, type: quasi_static, load_factor_g: [0, 0, -1], payload_kg: 0.612}
  - {name: boost-paper-70N, type: quasi_static, load_factor_g: [0, 0, 0], plate_force_N: [0, 0, -70]}
  - {name: boost-12g, type: quasi_static, load_factor_g: [0, 0, -12], payload_kg: 0.612}
  - {name: design-16g, type: quasi_static, load_factor_g: [0, 0, -16], payload_kg: 0.612}
  - {name: lateral-x-5g, type: quasi_static, load_factor_g: [5, 0, -1], payload_kg: 0.612}
  - name: tilt-roll-edge-1g
    type: quasi_static
    load_factor_g: [0, 0, -1]
    payload_kg: 0.612
    pose: {roll_deg: 10, pitch_deg: 0, heave_mm: 0}
  - name: pad-heave-step
    type: transient
    duration_s: 1.5
    load_factor_g: [0, 0, -1]
    payload_kg: 0.612
    servo_step: {at_s: 0.5, pose: {heave_mm: 0.5}}
    plant: fast
    output_hz: 1000
  - name: workspace-clearance
    type: clearance_sweep
    roll_deg: [-10, 10, 3]
    pitch_deg: [-10, 10, 3]
    heave_mm: [-6, 6, 2]
    min_clearance_mm: 0.5
