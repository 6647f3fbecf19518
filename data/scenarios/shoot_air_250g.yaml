# The default shot (shoot_default.yaml: a hovering Mavic at 8 m, kinematic) with the physical
# candidate net (net_air_250g.yaml), at the default contact (contact.frequency 20000 rad/s), stiff
# enough that the pocket cannot pass through the target: at 5000 (the default until 2026-12-24) the
# 250 g weights press the threads through the Mavic's surface (netcatch shoot warns) and every D7
# shot grazes; at 20000 none pierces.
includes: [shoot_default.yaml, net_air_250g.yaml]
target:
  position: [8.0, 0.0, -0.94]   # m, where this net's centre passes at 8 m (netcatch shoot --aim 8)
