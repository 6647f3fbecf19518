# The drag-free shot at the default target: shoot_default.yaml's hovering, kinematic Mavic with the
# named drag-free net (data/nets/drag_free.yaml: vacuum, 50 g weights; spread 25 deg as
# net_drag_free.yaml; the default shot until 2026-12-25, which this file reproduces key for key).
# The target sits on this net's centre path at 8 m (it drops ~0.79 m), where kinematic, free and
# 90 kg targets are all captured (issue 11); at (8, 0.05, -0.75), 4 cm off it, the capture is
# chaotic. Kept for the tests of contact mechanics and as the "before" of issue 9 D7.
includes: [shoot_default.yaml, ../nets/drag_free.yaml]
launch:
  spread_angle_deg: 25          # deg, as net_drag_free.yaml (the in-class default)
target:
  position: [8.0, 0.02, -0.79]  # m, world: on the drag-free net centre's measured path at 8 m
