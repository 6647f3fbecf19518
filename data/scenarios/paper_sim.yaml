# The paper's simulation (section VII-A, Fig. 5): 4 pursuers, the target on a 10 m circle at 3 m/s,
# bearing noise 0.01 rad, each pursuer hearing one neighbour (ring), estimation every 0.1 s.
# M300-class pursuers (data/vehicles/m300.yaml), a Mavic-class target (data/vehicles/mavic.yaml).
includes: [../vehicles/m300.yaml, ../vehicles/mavic.yaml]
name: paper_sim
duration: 30.0                 # s
seed: 1
rates:
  physics_hz: 500              # Hz, RK4 + attitude loop
  control_hz: 50               # Hz, MPC / formation / gimbal / fire decision
  estimation_hz: 10            # Hz, paper: dt = 0.1 s
pursuers:
  count: 4
  start_center: [0, 0, 10]     # m, the target circle's centre
  start_radius: 18.0           # m
  start_height: 4.0            # m above start_center: in the air, hovering
  start_phase_deg: 45
target:
  motion: circle
  center: [0, 0, 10]           # m
  radius: 10.0                 # m
  speed: 3.0                   # m/s
formation:
  radius: 4.0                  # m, horizontal slot distance (gun axis: 45 deg down, 5.7 m to the target)
  height_offset: auto          # radius tan(45 deg): the gun points at the target
  min_separation: 2.0          # m
  safety_distance: 4.0         # m
mpc:
  horizon: 20
  dt: 0.1                      # s
  q: [1.0, 1.0, 1.0]
  r: [0.1, 0.1, 0.1]
gimbal:
  reference: bearing
sensing:
  model: synthetic
  noise_sigma: 0.01            # rad (paper)
  dropout_probability: 0.0
  latency: 0.0
  fov: rect                    # H20T wide camera: about 82 x 66 deg
  fov_horizontal_half_angle_deg: 41
  fov_vertical_half_angle_deg: 33
estimation:
  method: stt
  bearing_sigma: 0.01
comms:
  topology: ring
  ring_neighbours: 1           # paper: information from one adjacent MAV
modes:
  commands: ["0 search", "2 surround", "20 capture"]   # armed at 20 s: the paper fires at 20.5 s
fire:
  test: static
  dwell: 0.5                   # s (paper)
  after_miss: end
scorer:
  kind: full_net               # every shot scored by the full net + contact on the true target at fire
                               # time (pursuit/full_net_scorer.h); envelope: the envelope's opinion
  window: 0                    # s, 0 = the net scenario's duration (1 s); the shot stops at the verdict
  mesh: meshes/target_mavic.obj
  target_motion: kinematic     # the true p, v, a at fire time held over the shot
output:
  compare_estimators: [plkf, ckf]
