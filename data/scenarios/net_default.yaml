# The default net shot of `netcatch net`: the default net (data/nets/default.yaml) launched from
# the folded state along +x at 20 m/s, 1 s of flight, output at 1 kHz.
includes: [../nets/default.yaml]
launch:
  muzzle_position: [0, 0, 0]    # m, world
  direction: [1, 0, 0]          # launch axis, world
  speed: 20.0                   # m/s, knots
  corner_speed: 22.0            # m/s, corner masses
  spread_angle_deg: 25          # deg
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
