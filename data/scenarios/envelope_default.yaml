# The envelope lookup table shipped in data/envelope/default.json: `netcatch envelope build`
# sweeps the grid below with the full default net (data/nets/default.yaml) launched from a gun
# mounted 45 deg below the body x axis of a level pursuer, 1 s of flight sampled at 100 Hz.
# Rebuild after changing any net or launch value: loading a table built for other values is
# refused (its hash names them).
includes: [net_default.yaml]
duration: 1.0                   # s of flight per grid node
output:
  rate_hz: 100                  # Hz, corner samples stored
table:
  shooter_vx: [-2, 0, 2, 4, 6]  # m/s, body forward: pursuers closing in or holding back
  shooter_vy: [-2, 0, 2]        # m/s, body left
  shooter_vz: [-2, 0, 2]        # m/s, body up
  wind_x: [0]                   # m/s, along the heading (no effect: the default net has no air drag)
  mount_pitch_deg: 45           # deg, paper: the net gun is fixed 45 deg downwards
  open_fraction: 0.5            # -
  capture_fraction: 0.4         # -, time-of-flight test: the corner quad scaled by this about its
                                #    centroid. Calibrated on `netcatch envelope validate` (seed 1, 2000
                                #    draws): accuracy 0.878 at 1.0, 0.966 at 0.5, 0.969 at 0.4, 0.9695 at
                                #    0.3; 0.4 keeps false fires at 1 % with fewer missed opportunities
