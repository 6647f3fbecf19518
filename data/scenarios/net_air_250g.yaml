# The physical candidate of issue 9 D2 (data/nets/air_250g.yaml: air drag, 250 g weights, nylon
# damping) launched as the default shot but at spread 20 deg: >= 60 % of the nominal mouth from
# 3.98 to 8.05 m along the axis (min over 4-8 m 0.618). The window with >= 60 % is about 4 m long
# in every design swept, so 4-8 m holds only at spread 20 +- 0.5 deg and C_d 1.0 (0.8 / 1.2: 0.56 /
# 0.52): nominally met, not robustly.
includes: [net_default.yaml, ../nets/air_250g.yaml]
launch:
  spread_angle_deg: 20          # deg
