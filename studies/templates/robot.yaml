# A 3-RRS payload stabiliser: three servos turn cranks, each crank drives a rod through a
# revolute elbow, and the rods meet the top plate at ball joints. Written by `stewie init
# robot`; it runs as it is. Change the numbers to your robot's: every key is listed, with its
# unit, range and default, in docs/reference.md. Lengths are mm, angles deg, masses g.
#
# This one: three MG996R servos, 25 mm cranks, 90 mm rods, a 150 mm aluminium plate.

name: my-3rrs
# No rated capacity here: a rating is not a property of the parts, and a made-up one would
# govern your verdict. Cases report the plate load and what the model itself supports
# (capacity.model_limited_N) either way. If your team rates the robot, say so, e.g.
#   capacity: {rated_kgf: 5.0, basis: whole_robot, includes_factor_of_safety: false}
ground_to_servo_axis_mm: 60           # height of the servo axes above the ground (reports only)

layout:
  leg_azimuth_deg: [90, 210, 330]     # legs 120 deg apart, leg1 on +y
  servo_axis_radius_mm: 50            # servo axes 50 mm from the centre
  ball_radius_mm: 75                  # ball centres 75 mm from the plate centre (50 + 25: rods vertical at home)
  ball_below_plate_mm: 10             # ball centres 10 mm below the plate's top surface
  crank_length_mm: 25                 # servo axis to elbow
  rod_length_mm: 90                   # elbow to ball centre

servo:
  model: MG996R
  stall_torque_kgcm: 9.4              # datasheet, at 4.8 V (11 kg-cm at 6 V)
  speed_s_per_60deg: 0.17             # datasheet, at 4.8 V
  travel_deg: [-40, 40]               # what the mechanism may use of the servo's rotation
  pwm_us: {min: 500, neutral: 1500, max: 2500, range_deg: 180, direction: [1, 1, 1]}
  mass_g: 55                          # datasheet
  deadband_us: 5                      # datasheet
  # The output shaft where it leaves its bearing: checked for bending and torsion.
  # ASSUMPTION: the MG996R's 25-tooth brass spline, 5.9 mm, about 6 mm from bearing to horn.
  shaft: {diameter_mm: 5.9, bearing_to_horn_mm: 6, material: brass}
  # The position loop's gain, damping and rotor inertia default from the stall torque and the
  # speed (docs/dynamics.md); give them here when you have measured them.

# Declared strengths of the joints, checked with the ultimate factor (leave one out: not
# checked). Put your parts' own numbers here; these are for M3 hardware and a 6 mm ball link.
allowables: {ball_pullout_N: 60, ball_bearing_N: 800, elbow_shear_N: 2400, elbow_bearing_N: 3700}

# Body frames: crank with x from the servo axis to the elbow; rod with x from the elbow to the
# ball; plate at the top surface's centre, z up; base z up, servo axes at z = 0.
bodies:
  plate:
    parts:
      - name: top_plate
        shape: {cylinder: {radius_mm: 75, length_mm: 5, axis: z}}
        position_mm: [0, 0, -2.5]
        material: Al6061
  crank:
    section: {rectangle: {width_mm: 12, height_mm: 6}, material: Al6061}
    parts:
      - name: horn_arm
        shape: {box: {size_mm: [35, 12, 6]}}   # 5 mm behind the axis to 5 mm past the elbow
        position_mm: [12.5, 0, 0]
        material: Al6061
  rod:
    parts:
      - name: rod
        shape: {cylinder: {radius_mm: 4, length_mm: 90, axis: x}}
        position_mm: [45, 0, 0]
        material: Al6061
      - name: ball_joint
        shape: {sphere: {radius_mm: 6}}
        position_mm: [90, 0, 0]
        material: POM
  base:
    parts:
      - name: base_plate
        shape: {cylinder: {radius_mm: 85, length_mm: 5, axis: z}}
        position_mm: [0, 0, -30]
        material: Al6061
      - name: servo1
        shape: {box: {size_mm: [19.7, 40.7, 42.9]}}
        position_mm: [0, 50, -10]
        rotation_deg: [0, 0, 90]
        material: ABS
        mass_g: 55
      - name: servo2
        shape: {box: {size_mm: [19.7, 40.7, 42.9]}}
        position_mm: [-43.3, -25, -10]
        rotation_deg: [0, 0, 210]
        material: ABS
        mass_g: 55
      - name: servo3
        shape: {box: {size_mm: [19.7, 40.7, 42.9]}}
        position_mm: [43.3, -25, -10]
        rotation_deg: [0, 0, 330]
        material: ABS
        mass_g: 55
