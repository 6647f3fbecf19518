# The paper's field experiments (section VII-B, Table I: 11 captures in 17 trials, 64.7 %):
# 3 M300-class pursuers take off from the ground, search, surround and capture a Mavic-class target
# flying at 4 m/s with up to 1 m/s^2 of random acceleration, under realistic degradations:
# detection dropouts, camera-to-estimate latency, Zigbee latency and loss, and gusty wind.
includes: [../vehicles/m300.yaml, ../vehicles/mavic.yaml]
name: paper_field
duration: 60.0                 # s
seed: 1000
rates:
  physics_hz: 500
  control_hz: 50
  estimation_hz: 10
pursuers:
  count: 3
  start_center: [0, 0, 0]      # m, take-off site
  start_radius: 20.0           # m
  start_height: 0.0            # on the ground
target:
  motion: random
  center: [0, 0, 12]           # m, start point and centre of the flight area
  speed: 4.0                   # m/s held (paper: 4 m/s)
  a_max: 1.0                   # m/s^2 (paper: 1 m/s^2)
  change_interval: 2.0         # s
  vertical_fraction: 0.2
  max_speed: 6.0               # m/s
  bound_radius: 25.0           # m
  altitude_band: 3.0           # m
wind:
  mean: [2.0, 1.0, 0.0]        # m/s, a light breeze
  gust_sigma: 1.0              # m/s
  gust_time: 2.0               # s
formation:
  radius: 4.0
  height_offset: auto
sensing:
  model: synthetic
  noise_sigma: 0.01            # rad
  dropout_probability: 0.1     # missed detections
  latency: 0.1                 # s, image capture to bearing (detector + gimbal timestamps)
  fov: rect
  fov_horizontal_half_angle_deg: 41
  fov_vertical_half_angle_deg: 33
  max_range: 120
estimation:
  method: stt
  bearing_sigma: 0.01
comms:
  topology: ring
  ring_neighbours: 2           # 3 pursuers: each hears the other two
  latency: 0.05                # s, Zigbee
  loss_probability: 0.1
modes:
  commands: ["0 takeoff", "5 search", "8 surround", "14 capture"]
  takeoff_height: 16.0         # m
fire:
  test: static                  # the paper's envelope test; time_of_flight (the calibrated table, issue 3)
                                #   captures 95 % of 100 trials vs 35 % with static (full-net verdicts,
                                #   contact.frequency 20000, capture fraction 0.5; README)
  dwell: 0.5
  after_miss: end
scorer:
  kind: full_net               # every shot scored by the full net + contact on the true target at fire
                               # time (pursuit/full_net_scorer.h); envelope: the envelope's opinion
  window: 0                    # s, 0 = the net scenario's duration (1 s); the shot stops at the verdict
  mesh: meshes/target_mavic.obj
  target_motion: kinematic     # the true p, v, a at fire time held over the shot
output:
  compare_estimators: [plkf, ckf]
