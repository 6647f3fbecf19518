# The drag-free shot: the named set data/nets/drag_free.yaml (vacuum, 50 g weights, xi 0.1 at the
# thread's axial mode, the in-class defaults) launched as the default shot but at spread 25 deg:
# the default net shot until 2026-12-25 (issue 9 D2). Its mouth reaches 90 % of the nominal area at
# 0.21 s (4.2 m), then recoils (33 % at 6.0 m, < 5 % by 8 m). Kept for the tests of integration
# mechanics and as the "before" of the default switch.
includes: [net_default.yaml, ../nets/drag_free.yaml]
launch:
  spread_angle_deg: 25          # deg, the in-class default
