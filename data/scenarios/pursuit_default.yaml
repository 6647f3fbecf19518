# The default scenario of `netcatch run`: 4 M300-class pursuers take off, search, surround and
# capture a Mavic-class target flying a figure-eight at 3 m/s; synthetic bearings (0.01 rad),
# STT over a ring where each pursuer hears one neighbour; envelope-scored shots.
includes: [../vehicles/m300.yaml, ../vehicles/mavic.yaml]
name: pursuit_default
duration: 40.0
seed: 7
pursuers:
  count: 4
  start_center: [0, 0, 0]
  start_radius: 15.0
  start_height: 0.0
target:
  motion: figure_eight
  center: [0, 0, 12]
  radius: 12.0                 # m, half-width of the eight
  speed: 3.0
sensing:
  noise_sigma: 0.01
  fov: rect
  fov_horizontal_half_angle_deg: 41
  fov_vertical_half_angle_deg: 33
estimation:
  method: stt
comms:
  topology: ring
  ring_neighbours: 1
modes:
  commands: ["0 takeoff", "5 search", "8 surround", "18 capture"]
  takeoff_height: 15.0
output:
  compare_estimators: [plkf, ckf]
scorer:
  kind: full_net               # every fired shot scored by the full net + contact on the true target
                               # (pursuit/full_net_scorer.h); envelope: the envelope's own opinion
fire:
  test: time_of_flight         # the better envelope decision (netcatch envelope validate); static is the paper's
