# The default net (issue 9 D2, since 2026-12-25): a 19 x 19 nylon knot net (365 nodes with the
# corner masses) flying in AIR, with 250 g corner weights and braided nylon's thread damping taken as
# symplectic Euler's split stage. Launched by data/scenarios/net_default.yaml at spread 20 deg (the
# design point: >= 60 % of the nominal mouth over 4-8 m along the axis, README "Thread material and
# the physical default net"), shot by shoot_default.yaml. Until 2026-12-25 this was the named set
# air_250g.yaml; the former drag-free default is the named set data/nets/drag_free.yaml (= the
# in-class defaults of NetParams). Every value carries its unit and a one-line source.
net:
  nodes_per_side: 19            # -      paper V-C: N = Ns^2 + 4 = 365 nodes
  side_length: 2.0              # m      2 m x 2 m knot grid: a hand-held / drone net-gun size class
  thread_radius: 0.0005         # m      1 mm nylon braid, common for drone-capture nets
  thread_density: 1140          # kg/m^3 nylon 6,6 density (1.14 g/cm^3)
  young_modulus: 2.5e9          # Pa     nylon 6,6 tensile modulus range 2-4 GPa; 2.5 GPa mid-low for braid
  knot_density: 1140            # kg/m^3 knots are the same nylon
  knot_length: 0.005            # m      about 5 mm of thread tied up per knot
  # Corner weights: 250 g steel spheres. Per unit drag area the net is ~300x lighter than a steel
  # weight, so in air the weights must carry its drag. Swept (folded launch, 20 / 22 m/s, spread
  # 20 deg): the smallest mouth fraction over 4-8 m along the axis is 0.13 with 50 g weights, 0.46
  # with 100 g, 0.60 with 200 g, 0.62 with 250 g, 0.63 with 300 g. Gun impulse 4 x 0.25 x 22 = 22 N s.
  corner_mass: 0.25             # kg     each of the 4 weights
  corner_thread_length: 0.3     # m      corner (lead) lines a few tenths of a metre long
  # Thread damping as data/nets/damped.yaml (braided nylon: 10-20 % of a load cycle's work lost,
  # xi = -ln(1 - loss) / (2 pi) = 0.017-0.036, sources there), set at this net's own breathing mode:
  # its 250 g weights fired radially from the flat net stay taut 39 ms, half a period: 80 rad/s.
  # Without it (xi 0.1 at the thread's 41,900 rad/s) the 4-8 m minimum is 0.594 instead of 0.618.
  damping_ratio: 0.025          # -      xi_a at omega_n1
  first_natural_frequency: 80   # rad/s  omega_n1: the breathing mode on 250 g weights
  # Air: quadratic drag on each thread segment's velocity normal to it, sphere drag on the weights.
  # A thread is a circular cylinder in cross-flow at Re = V d / nu = 20 m/s x 1 mm / 1.5e-5 m^2/s
  # ~ 1.3e3 (5-25 m/s: 3e2-1.7e3): C_d ~ 1.0 on the subcritical plateau (Wieselsberger's data,
  # Schlichting & Gersten, Boundary-Layer Theory, Fig. 1.4; White, Fluid Mechanics, Fig. 7.16a).
  drag_model: air               # -      net/include/netcatch/net/net_dynamics.h
  drag_coefficient: 1.0         # -      circular cylinder, Re ~ 1e3
  air_density: 1.225            # kg/m^3 ISA sea level
  wind: [0, 0, 0]               # m/s    still air
  # A weight is a smooth sphere at Re = 22 m/s x 39 mm / 1.5e-5 m^2/s ~ 6e4: C_d 0.47 below the
  # drag crisis (Re < 2e5; White, Fluid Mechanics, Fig. 7.16b; Hoerner, Fluid-Dynamic Drag, 3-7).
  corner_drag_coefficient: 0.47 # -      smooth sphere, subcritical Reynolds number
  corner_radius: 0.0197         # m      250 g steel sphere (7850 kg/m^3): r = (3 m / (4 pi rho))^(1/3)
solver:
  # The dashpot of eq. (3) damping 80 rad/s overdamps the lumped threads' own ringing; in the thread
  # force the explicit step would follow it (218,000 steps per second of flight). As symplectic
  # Euler's split damping stage (net/split_damping.h): 14,000 steps, the 4-8 m minimum 0.613-0.618.
  # The other methods (RK4, CVODE) use the force law whatever this says.
  damping: split                # -      eq. (3)'s dashpot as a stage of symplectic Euler
