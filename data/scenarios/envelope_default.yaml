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
  capture_fraction: 0.5         # -, time-of-flight test: the corner quad scaled by this about its
                                #    centroid. Calibrated on `netcatch envelope validate` (seed 1, 2000
                                #    box draws, contact.frequency 20000; summary.json capture_fraction_scan,
                                #    accuracy on all draws): 0.896 at 1.0, 0.942 at 0.8, 0.9655 at 0.6,
                                #    0.9645 at 0.5, 0.9555 at 0.4, 0.951 at 0.3. 0.6 and 0.5 differ by 2 of
                                #    2000 draws; 0.5 keeps false fires below 1 % (0.65 % vs 1.6 %), and the
                                #    training half alone (tof_refit) picks it too. At the former contact
                                #    (5000) the same scan chose 0.4 (0.969 at 0.4, 0.966 at 0.5).
