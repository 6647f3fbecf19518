# The drag-free net: a 19 x 19 nylon knot net (365 nodes with the corner masses) flying in vacuum,
# 50 g corner weights, the parameter set of DESIGN.md. The default net until 2026-12-25 (issue 9 D2:
# data/nets/default.yaml is now the physical net in air); kept as a named set for what needs a net
# whose centre is ballistic (the shooter's velocity only shifts it, wind does nothing, a miss can be
# proven early: shoot.h FreeFlightBound) and for the tests of integration and contact mechanics.
# Launched by data/scenarios/net_drag_free.yaml (spread 25 deg), shot by shoot_drag_free.yaml.
# Every value carries its unit and a one-line source or justification.
# These equal the in-class defaults of NetParams (net/include/netcatch/net/net_config.h) and of the
# solver (solver.damping force); a test keeps the two identical (core_test ConfigSchema.*).
net:
  nodes_per_side: 19            # -      paper V-C: N = Ns^2 + 4 = 365 nodes
  side_length: 2.0              # m      2 m x 2 m knot grid: a hand-held / drone net-gun size class
  thread_radius: 0.0005         # m      1 mm nylon braid, common for drone-capture nets
  thread_density: 1140          # kg/m^3 nylon 6,6 density (1.14 g/cm^3)
  young_modulus: 2.5e9          # Pa     nylon 6,6 tensile modulus range 2-4 GPa; 2.5 GPa mid-low for braid
  knot_density: 1140            # kg/m^3 knots are the same nylon
  knot_length: 0.005            # m      about 5 mm of thread tied up per knot
  corner_mass: 0.05             # kg     50 g corner weights, typical of launched nets
  corner_thread_length: 0.3     # m      corner (lead) lines a few tenths of a metre long
  damping_ratio: 0.1            # -      xi_a: light structural damping of a polymer thread
  first_natural_frequency: auto # rad/s  (pi / l0) sqrt(E / rho): first axial mode of a grid thread
  drag_model: paper             # -      the paper's printed relative-velocity form
  drag_coefficient: 0.0         # -      off by default: the paper gives no value
  air_density: 1.225            # kg/m^3 ISA sea level
  wind: [0, 0, 0]               # m/s    still air
  corner_drag_coefficient: 0.47 # -      smooth sphere, subcritical Reynolds number
  corner_radius: 0.0115         # m      50 g steel sphere (7850 kg/m^3) has r = 11.5 mm
solver:
  damping: force                # -      eq. (3)'s dashpot in the thread force (the in-class default)
