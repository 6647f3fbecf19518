# A measured shot for `netcatch net calibrate` (README "Calibrating the launch to a measured shot";
# the format is the MeasuredShot schema of net/include/netcatch/net/calibrate.h).
#
#   netcatch net calibrate data/calibration/measured_example.yaml [CONFIG] [--set k=v] [--out DIR]
#
# Every time is from the launch (t = 0: the net leaves the muzzle), every distance along the gun
# axis from the muzzle, every area projected on the plane normal to the net's flight. Each figure
# needs its 1-sigma error in `sigma`. All keys are required except the corner-separation pair
# (give both or neither), the optional netting-centre pair (measured.centre_distance_times and
# measured.centre_distance, m along the axis, with sigma.centre_distance: the middle knot's
# distance; it pins the knot speed, README) and fit.max_shots.
#
# These figures are a synthetic film: a netcatch shot of the drag-free net (issue 9, December 2026:
# data/scenarios/net_drag_free.yaml, the default until 2026-12-25) with spread_angle_deg 28,
# corner_speed 23.3 m/s and speed 19 m/s, recorded at 10 kHz (a 10,000-frame/s camera), read off and
# rounded as a person would. Fit it with that net:
#   netcatch net calibrate data/calibration/measured_example.yaml data/scenarios/net_drag_free.yaml
# From its launch (25 deg, 22 m/s, 20 m/s) it gives back about 28.4 deg, 23.1 m/s and 19.5 m/s: the
# knot speed is the least determined (about +-0.5 m/s here), see the README. (Fitted with the default net in
# air, no launch of these three keys films like this: the fit converges to chi^2 307 on 8 degrees of
# freedom, residuals up to 12.7 sigma, and exits 3, inconsistent.)
measured:
  time_to_max_opening: 0.1776       # s    launch to the widest mouth
  distance_to_max_opening: 3.571    # m    the mouth (centroid of the net's edge) from the muzzle then
  max_mouth_area: 3.617             # m^2  the widest mouth (area enclosed by the net's edge)
  corner_separation_times: [0.02, 0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16]   # s
  corner_separation: [0.780, 1.214, 1.635, 2.039, 2.423, 2.783, 3.105, 3.336]  # m, mean of the two diagonals between opposite corner masses
sigma:                              # 1-sigma errors of the readings
  time_to_max_opening: 0.001        # s    one frame at 1,000 frames/s
  distance_to_max_opening: 0.02     # m    2 cm against range marks
  max_mouth_area: 0.02              # m^2  0.5 % of the net's 4 m^2
  corner_separation: 0.01           # m    each reading
fit:
  free: [launch.spread_angle_deg, launch.corner_speed, launch.speed]   # any of these and net.drag_coefficient
  max_shots: 400                    # net shots the fit may run (0.02-0.1 s each); the default
