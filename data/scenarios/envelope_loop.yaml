# The envelope table of the pursuit loop (issue 10, deliverable 4): `netcatch envelope build
# data/scenarios/envelope_loop.yaml` writes data/envelope/loop.json. Same net and launch as
# envelope_default.yaml (same hash: decision logs of runs with either table validate with both);
# the grid comes from the decision states the loop produces (netcatch batch ... --set
# output.decision_states=true; paper_field and pursuit_default, issue-10 notes): the velocity in
# the gun's heading frame and the launch axis's pitch below the horizontal (the pursuer's
# attitude), with the net's rim for the rim test.
includes: [net_default.yaml]
duration: 1.0                   # s of flight per grid node
output:
  rate_hz: 100                  # Hz, corner and rim samples stored (the hash includes it: as the default table)
table:
  shooter_vx: [-6, -3, 0, 3, 6, 9] # m/s, heading frame: the loop's states span -4.8..5.3 (0.5-99.5 %); the
                                #   air net's loop reaches 8.1 (1.1 % of its states beyond 6, main 1a804ee)
  shooter_vy: [-6, -3, 0, 3, 6] # m/s: -4.7..4.9
  shooter_vz: [-1.5, 1.5]       # m/s: -1.0..0.7
  wind_x: [0]                   # m/s: the loop queries its tables at wind_x 0 (pursuit/src/autofire.cc
                                #   TableConditions: the pursuers do not estimate the wind), so a wind
                                #   axis would be built and never read; the full-net scorer flies the
                                #   shot in the true wind (the decision's error in wind is the loop's)
  axis_pitch_deg: [25, 45, 65]  # deg below the horizontal: the loop's 29..62 (mount 45 +- the tilt)
  mount_pitch_deg: 45           # deg, the gun's mount (gun.pitch_deg)
  open_fraction: 0.5
  capture_fraction: 0.75        # -, the tof test (as the default table)
  rim_angles: 16                # rays of the stored rim
  rim_margin: 0.2               # m, the target's half-extent in the net plane (Mavic-class 0.32 x 0.24 m)
