# The default shot of `netcatch shoot`: the default net (data/nets/default.yaml: air drag, 250 g
# weights, nylon damping; net_default.yaml's launch at spread 20 deg) launched along +x at 20 m/s at
# a Mavic-class target hovering 8 m ahead where the net's centre passes, kinematic (it holds its path
# whatever the net does): a capture. The net reaches it at ~TOF s;
# the verdict is taken 0.15 s later and the shot ends there (capture.stop_at_verdict: true, the
# default); `netcatch shoot --full-window` (stop_at_verdict: false) runs the whole 1 s to show what
# the net does afterwards (the contact then costs most of the shot).
includes: [net_default.yaml]
target:
  mesh: meshes/target_mavic.obj   # made by netcatch_make_meshes (data/meshes/README.md)
  motion: kinematic               # kinematic | free
  position: [8.0, 0.0, -0.94]     # m, world: where this net's centre passes at 8 m (netcatch shoot --aim 8)
  velocity: [0.0, 0.0, 0.0]       # m/s
  acceleration: [0.0, 0.0, 0.0]   # m/s^2
  yaw: 0.0                        # rad
  mass: 0.9                       # kg
contact:
  frequency: 20000                # rad/s, contact natural frequency (mass-proportional penalty;
                                  # at 5000 the 250 g weights' pull presses the threads through the
                                  # target and every D7 shot grazes; at 20000 none pierces)
  damping_ratio: 0.5              # -
  friction_coefficient: 0.3       # -
  thickness: 0.005                # m, contact skin
  step_fraction: 0.1              # -, explicit step near the target: h * frequency <= this
capture:
  judge_delay: 0.15               # s, verdict this long after first contact
  hold_time: 0.1                  # s, contact held over this time before it
  enclosure_margin: 0.0           # m, target centre inside the net outline by this
  stop_at_verdict: true           # -, end the shot at the verdict (false: the whole duration)
output:
  rate_hz: 200                    # Hz
