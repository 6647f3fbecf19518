# The drag-free net (data/nets/drag_free.yaml, the default until 2026-12-25) with the thread damping of braided nylon (issue 9 D6).
# Kelvin-Voigt, eq. (3): c_j = 2 xi k_j / omega_n1, so a motion of frequency w has the damping ratio
# xi w / omega_n1. The paper defines omega_n1 as "the first natural frequency of the net"; xi is set
# there, at the frequency of the net's own recoil (the drag-free net sets xi = 0.1 at the first axial
# mode of one grid thread, 41,900 rad/s: at the recoil that is a damping ratio of 0.0004, an elastic net).
#  - omega_n1: the breathing mode of the open net on its corner weights. Measured (net_physics_test
#    `ThreadDamping.*` repeats it): the flat net at rest with its weights fired radially at 1 m/s
#    (zero gravity, no drag, no damping) stays taut 17.9 ms, half a period: 175 rad/s for the 50 g
#    weights (39 ms, 80 rad/s for 250 g). Estimate: the corner thread in series with the two taut
#    edges, k = 1 / (1 / (2 k_grid / 18) + 1 / k_corner) = 1,510 N/m, on 50 g: 174 rad/s.
#  - xi: braided nylon line returns 80-90 % of the work put into a load-unload cycle (hysteresis
#    10-20 %: climbing- and anchor-rope data quoted in "Can nylon rope melt due to load cycling",
#    sail-delmarva.blogspot.com, 2016; rope test methods: Toomey, "The dynamic behavior of nylon and
#    polyester rope under simulated towing conditions", MIT thesis, 1988; rope friction models:
#    Leuthaeusser, Proc. IMechE P (2016), doi 10.1177/1754337116651184). A snap taut of a
#    Kelvin-Voigt line is one load-unload cycle that returns exp(-2 pi xi / sqrt(1 - xi^2)) of the
#    energy: a loss psi of 15 % is xi = -ln(1 - psi) / (2 pi) = 0.026; 10-20 % is 0.017-0.036.
#    HMPE (Dyneema) lines lose less per cycle; no cited number here: set xi = -ln(1 - psi) / (2 pi)
#    from the line's measured loss psi (and omega_n1 again if the weights change).
# Cost: a dashpot that damps 175 rad/s this much overdamps the lumped threads' own ringing
# (26,000 rad/s: zeta ~ 4); in the thread force the explicit step has to follow it (net/fixed_step.h):
# 101,000 steps for 1 s of flight against 15,000 for the default net. So this set takes the dashpot
# as symplectic Euler's split damping stage (net/split_damping.h): 14,000 steps, the same ring-down
# (0.9188 of the weights' speed returned; the force law at its own step 0.9189), about 2x the
# default net's CPU instead of 2.9x (README "Thread material"). solver.damping=force restores the
# force law (and its step).
includes: [drag_free.yaml]
net:
  damping_ratio: 0.025          # -      xi_a at omega_n1: 14.5 % of the work lost per snap taut
  first_natural_frequency: 175  # rad/s  omega_n1: the net's breathing mode on its 50 g weights
solver:
  damping: split                # -      eq. (3)'s dashpot as a stage of symplectic Euler (the other methods: the force law)
