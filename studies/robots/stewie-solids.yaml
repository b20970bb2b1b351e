# STEWIE with simple solids: the parametric description the CAD is generated from
# (stewie geometry make-reference). The reference robot, stewie.yaml, loads the CAD.
# STEWIE, the reference 3-RRS payload stabiliser (Anand et al., "Design and control of a
# robotic payload stabilization mechanism for rocket flights", IEEE Access).
# Values marked PAPER are printed in the paper; values marked ASSUMPTION are not given there
# and were chosen to agree with its figures (85 mm width, 110-125 mm height, 79 mm leg).
# Units are in the key names; stewie converts them to SI when it reads this file.

name: STEWIE
# PAPER: "maximum load capacity of the robot", 10.91 kgf; it follows from 2.5 kg-cm per servo
# with its factor of safety of 1.5 and 85 % motor efficiency already in it, so no second
# factor is applied. The paper calls it the capacity "of each leg" in one place and of "the
# whole robot" in another; its own load chain (66.66 N per link) is per leg, but 10.91 kgf is
# the payload figure it quotes for the robot, so the basis here is the whole robot.
capacity: {rated_kgf: 10.91, basis: whole_robot, includes_factor_of_safety: true}
# Height of the servo axes above the ground. ASSUMPTION: puts the plate's top surface at
# 117.5 mm at home, the middle of the paper's 110-125 mm range (servo travel +-30 deg gives
# +-7.5 mm of heave with the 15 mm crank).
ground_to_servo_axis_mm: 45.5

layout:
  leg_azimuth_deg: [90, 210, 330]   # ASSUMPTION: legs 120 deg apart, leg1 on +y
  servo_axis_radius_mm: 22          # ASSUMPTION: servo axes 22 mm from the centre
  ball_radius_mm: 37                # ASSUMPTION: 22 + 15, so the rod is vertical at home
  ball_below_plate_mm: 8            # ASSUMPTION: ball centres 8 mm below the plate's top surface
  crank_length_mm: 15               # PAPER: link-1, from the load calculation
  rod_length_mm: 64                 # ASSUMPTION: 79 mm leg (PAPER) = 15 mm crank + 64 mm rod

servo:
  model: SG-90                      # PAPER
  stall_torque_kgcm: 2.5            # PAPER (datasheet: 1.8 kg-cm at 4.8 V)
  datasheet_stall_torque_kgcm: 1.8  # SG-90 datasheet, at 4.8 V
  allowable_stall: stall_torque     # margins against the paper's 2.5 (datasheet: against 1.8)
  holding_fraction: 1.0             # margins against stall itself; a servo holds less continuously
  speed_s_per_60deg: 0.1            # PAPER
  travel_deg: [-30, 30]             # ASSUMPTION: from the 110-125 mm height range
  # SG-90 datasheet pulses, sweeping 180 deg. ASSUMPTION: the three servos are rotated copies
  # of each other (base.servoN at 90/210/330 deg), so a longer pulse raises every crank tip.
  pwm_us: {min: 500, neutral: 1450, max: 2400, range_deg: 180, direction: [1, 1, 1]}
  mass_g: 9.0                       # PAPER
  # The position loop (dynamics/servo_model.h). Not in the paper or the datasheet:
  # ASSUMPTION: stall torque at 5 deg of error, the proportional band of analog micro servos
  # (2.5 kg-cm / 5 deg = 2.81 N m/rad).
  position_gain_Nm_per_rad: 2.81
  # ASSUMPTION: no damping beyond the motor's back-EMF, which the torque-speed line already
  # gives (stall / no-load speed = 0.0234 N m s/rad).
  damping_Nms_per_rad: 0.0
  deadband_us: 10                   # SG-90 datasheet: "dead band width 10 us" (0.95 deg)
  # ASSUMPTION: motor and gears reflected to the output = (stall / no-load speed) x the ~5 ms
  # mechanical time constant of a micro DC gear motor. About 100 times the crank's own inertia.
  rotor_inertia_kgm2: 1.17e-4
  # ASSUMPTION: the nylon gear train strips at 2 x stall (2 x 0.245 N m): a train carries its
  # own stall torque indefinitely, and hobby strip tests put nylon trains at ~1.5-3 x stall. No
  # SG-90 strip torque is published. Gear margins (the output shaft's torque) are against it.
  gear_strength_Nm: 0.49
  frame_hz: 50                      # the standard 20 ms servo frame: one command per frame
  backlash_deg: 0                   # ASSUMPTION: none modelled (the SG-90's nylon gears have ~1 deg)
  friction_Nm: 0                    # ASSUMPTION: none beyond the back-EMF
  # ASSUMPTION: the SG-90's output shaft is its nylon output gear's 4.8 mm spline, about 5 mm
  # from its bearing to the horn (the crank). Nylon yields at 70 MPa: about 0.76 N m of bending.
  shaft: {diameter_mm: 4.8, bearing_to_horn_mm: 5, material: nylon}

# Body frames (docs/conventions.md): crank C on the servo axis with x along the crank and z
# along the axis; rod R on the elbow axis with x toward the ball; plate P at the plate's
# reference point (top surface centre, where payload and plate forces act), z up; base = B.
# Shapes are simple solids until CAD parts are imported. Where the paper's table gives a
# mass, `mass_g` declares it and the shape keeps only the distribution.

# Compliance beyond the servo loops, for the vibration cases (docs/vibration.md). Each can be
# switched off (false: rigid) to isolate the servo modes.
structure:
  links: true                       # cranks and rods bend and twist as beams (sections below / from the CAD)
  joints: true                      # the servo output shaft, the elbow bolt and the ball socket are bushings
  # ASSUMPTION: the SG-90's nylon output shaft (4.8 mm, ~5 mm from its bearing to the horn):
  # 3 E I / L^3 = 1.6e6 N/m and E I / L = 13 N m/rad with E = 2.7 GPa.
  servo_shaft: {translational_N_per_m: 1.0e6, rotational_Nm_per_rad: 15}
  # ASSUMPTION: an M3 bolt through 3 + 3 mm of aluminium: bearing and shear ~2e7 N/m; clamped
  # against tilt ~50 N m/rad.
  elbow: {translational_N_per_m: 2.0e7, rotational_Nm_per_rad: 50}
  # ASSUMPTION: a 6 mm POM ball in an ABS socket, Hertz contact at ~20 N: ~1e6 N/m.
  ball: {translational_N_per_m: 1.0e6}
  damping_ratio: 0.02               # ASSUMPTION: 2 % structural damping, typical of bolted assemblies

# Declared strengths of the joints (checked with the ultimate factor). ASSUMPTION, each:
#   ball pull-out 30 N: a 6 mm POM ball snapped into a printed ABS socket holds a few kgf;
#   ball bearing 500 N: ABS at ~50 MPa over the ball's 6 x 3 mm projected seat, with margin;
#   elbow shear 2400 N: an M3 8.8 bolt, 5.03 mm^2 stress area at 0.6 x 800 MPa;
#   elbow bearing 3700 N: the 3 mm bolt on 3 mm of Al6061 at 1.5 x its 276 MPa yield.
allowables: {ball_pullout_N: 30, ball_bearing_N: 500, elbow_shear_N: 2400, elbow_bearing_N: 3700}

# The two MPU6050s (flight cases). Noise, bias, filter and rate default to the datasheet
# (dynamics/imu_model.h); each can be given here (gyro_noise_dps_per_rthz, accel_noise_ug_per_rthz,
# gyro_bias_dps, accel_bias_mg, dlpf_hz, sample_hz).
imus:
  plate: {position_mm: [20, 10, 3]}  # ASSUMPTION: the IMU board on the top plate, 22 mm off centre
  base: {position_mm: [25, 0, -20]}  # ASSUMPTION: on the base plate, below the servo axes
bodies:
  plate:
    parts:
      - name: top_plate             # PAPER: ABS, 53 g
        shape: {cylinder: {radius_mm: 42.5, length_mm: 4, axis: z}}   # ASSUMPTION: 85 mm disc
        position_mm: [0, 0, -2]
        material: ABS
        mass_g: 53
        mass_note: "PAPER: 53 g is the paper's top plate as flown; the CAD disc (85 mm, 4 mm, its sockets and centre hole) weighs 23 g in ABS. ASSUMPTION: the rest is what the disc does not draw (the IMU board, fasteners, the ball sockets). The declared mass governs the model, so the plate's own modes follow it"
  crank:
    # The crank's CAD part has holes and a hub: not a prism, so its beam section is declared
    # (the 10 x 6 mm bar it is cut from); the rod's comes from its CAD cylinder.
    section: {rectangle: {width_mm: 10, height_mm: 6}, material: Al6061}
    parts:
      - name: link1                 # PAPER: aluminium 6061, 13 g (with its servo horn)
        shape: {box: {size_mm: [25, 10, 6]}}   # ASSUMPTION: from 5 mm behind the axis to 5 mm past the elbow
        position_mm: [7.5, 0, 0]
        material: Al6061
        mass_g: 13
        mass_note: "PAPER: 13 g is the crank with its servo horn; the CAD draws the bar and the horn's hub (4 g in Al6061)"
  rod:
    parts:
      - name: link2                 # PAPER: aluminium 6061, 4 g
        shape: {cylinder: {radius_mm: 2.5, length_mm: 64, axis: x}}
        position_mm: [32, 0, 0]
        material: Al6061
        mass_g: 4
        mass_note: "PAPER: 4 g is the rod as built; ASSUMPTION: the difference from the CAD rod (3.4 g) is its rod-end threads and nut"
      - name: ball_joint            # PAPER: plastic, 3 g (carried by the rod end)
        shape: {sphere: {radius_mm: 6}}
        position_mm: [64, 0, 0]
        material: POM
        mass_g: 3
        mass_note: "PAPER: 3 g is the ball joint with its socket; the CAD draws the ball alone (1.3 g in POM)"
  base:                             # fixed to the rocket: reported, not loaded
    parts:
      - name: base_plate            # PAPER: steel, 85 g
        shape: {cylinder: {radius_mm: 42.5, length_mm: 2, axis: z}}
        position_mm: [0, 0, -44.5]
        material: steel
        mass_g: 85
      - name: middle_plate          # PAPER: steel, 105 g
        shape: {cylinder: {radius_mm: 42.5, length_mm: 2.5, axis: z}}
        position_mm: [0, 0, -14]
        material: steel
        mass_g: 105
      - name: servo1                # PAPER: SG-90, 9 g
        shape: {box: {size_mm: [11.8, 22.2, 22.7]}}
        position_mm: [0, 16, -6]
        rotation_deg: [0, 0, 90]
        material: ABS
        mass_g: 9
        mass_note: "PAPER: 9 g is the SG-90's datasheet mass (motor, gears, board); the CAD box is its envelope in ABS (6.2 g)"
      - name: servo2
        shape: {box: {size_mm: [11.8, 22.2, 22.7]}}
        position_mm: [-13.86, -8, -6]
        rotation_deg: [0, 0, 210]
        material: ABS
        mass_g: 9
        mass_note: "PAPER: 9 g is the SG-90's datasheet mass (motor, gears, board); the CAD box is its envelope in ABS (6.2 g)"
      - name: servo3
        shape: {box: {size_mm: [11.8, 22.2, 22.7]}}
        position_mm: [13.86, -8, -6]
        rotation_deg: [0, 0, 330]
        material: ABS
        mass_g: 9
        mass_note: "PAPER: 9 g is the SG-90's datasheet mass (motor, gears, board); the CAD box is its envelope in ABS (6.2 g)"
