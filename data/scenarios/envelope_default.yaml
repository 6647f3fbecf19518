# The envelope lookup table shipped in data/envelope/default.json: `netcatch envelope build`
# sweeps the grid below with the full default net (data/nets/default.yaml: air drag, 250 g weights,
# nylon damping; net_default.yaml's launch at spread 20 deg) launched from a gun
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
  wind_x: [-3, 0, 3]            # m/s, along the heading (the net flies in air: wind moves it). paper_field's
                                #    wind is 2.2 m/s mean + 1 m/s gusts: along the heading within +-3.2 m/s.
                                #    Wind across the heading is not an axis (the table's limit).
  mount_pitch_deg: 45           # deg, paper: the net gun is fixed 45 deg downwards
  open_fraction: 0.5            # -
  capture_fraction: 0.75        # -, time-of-flight test: the corner quad scaled by this about its
                                #    centroid. Calibrated for the default net in air (2026-12-25) on
                                #    `netcatch envelope validate` (seed 1, 2000 box draws, no twins,
                                #    contact.frequency 20000 with the stiffened skin, stiffness_mass
                                #    0.008; accuracy on all draws). summary.json capture_fraction_scan:
                                #    0.9305 at 1.0, 0.976 at 0.8, 0.9645 at 0.6, 0.943 at 0.5, 0.93 at 0.4;
                                #    finer, each draw decided again through this table at the fraction
                                #    (netcatch.EnvelopeTable.time_of_flight on draws.csv, which reproduces
                                #    the run's own 0.5 and 1.0 decisions on all 2000 draws): 0.960 at 0.9,
                                #    0.9685 at 0.85, 0.976 at 0.8, 0.979 at 0.75, 0.978 at 0.7, 0.974 at
                                #    0.65. 0.75 is the best and keeps false fires below 1 % (0.65 %; 0.8:
                                #    1.5 %); the training half alone (tof_refit, on the scan's grid) picks
                                #    0.8. The drag-free net's scan (2026-12-24) chose 0.5; at the former
                                #    contact (5000) 0.4.
