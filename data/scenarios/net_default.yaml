# The default net shot of `netcatch net`: the default net (data/nets/default.yaml: air drag, 250 g
# weights, nylon damping as the split stage) launched from the folded state along +x at 20 m/s,
# spread 20 deg, 1 s of flight, output at 1 kHz. It keeps >= 60 % of the nominal mouth from about 4
# to 8 m along the axis (min over 4-8 m 0.613-0.618); the window with >= 60 % is about 4 m long in
# every design swept, so 4-8 m holds only at spread 20 +- 0.5 deg and C_d 1.0 (0.8 / 1.2: 0.56 /
# 0.52): nominally met, not robustly (README "Thread material and the physical default net").
# The former default shot (drag-free net, spread 25 deg): net_drag_free.yaml.
includes: [../nets/default.yaml]
launch:
  muzzle_position: [0, 0, 0]    # m, world
  direction: [1, 0, 0]          # launch axis, world
  speed: 20.0                   # m/s, knots
  corner_speed: 22.0            # m/s, corner masses
  spread_angle_deg: 20          # deg, the default net's design point (swept: 25 closes by 5-6 m, 15 opens after 5 m)
  fold_scale: 0.1               # -
  shooter_velocity: [0, 0, 0]   # m/s
gravity: [0, 0, -9.81]          # m/s^2
duration: 1.0                   # s
solver:
  method: explicit              # symplectic Euler at its automatic (stability-bound) step; the
                                # fastest method meeting the accuracy goal. CVODE: bdf-klu, adams...
  rtol: 1.0e-6                  # CVODE methods only
  atol: 1.0e-8                  # m, CVODE methods only
output:
  rate_hz: 1000                 # Hz
