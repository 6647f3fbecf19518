# The benchmark shot: the drag-free net and launch (net_drag_free.yaml: 50 g weights, spread 25 deg,
# the default until 2026-12-25), but E = 3 GPa nylon with quadratic air drag on
# every thread segment and corner mass (the configuration of the performance goals of issue 2).
# Air drag damps the crumpling after full opening, so corner trajectories are reproducible to
# millimetres over the whole second and an accuracy claim means something (without drag the
# net's late motion is chaotic: two converged integrations differ by centimetres).
includes: [net_drag_free.yaml]
net:
  young_modulus: 3.0e9          # Pa, nylon 6,6 upper-middle value
  drag_model: air
  drag_coefficient: 1.2         # -, circular cylinder in cross-flow, Re ~ 1e3
