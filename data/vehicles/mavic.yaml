# DJI Mavic 2 class target (paper section VI-B: "the target MAV (DJI Mavic)").
# Included by scenarios as `includes: [../vehicles/mavic.yaml]`; the values land in target.vehicle.
# The target's motion is kinematic (target.motion); these values give its size and mass for
# separation, scoring and the vision renderer, and bound what a motion may plausibly ask.
# Sources: DJI Mavic 2 Pro specifications (dji.com/mavic-2/info) where published; else estimates.
target:
  vehicle:
    name: mavic
    # kg, DJI spec: Mavic 2 Pro take-off weight 907 g.
    mass: 0.907
    # kg m^2, estimate: four 0.04 kg motor/prop sets at the 354 mm diagonal (spec) as point masses
    # (Jxx = Jyy = 0.0025, Jzz = 0.005) plus a 0.75 kg 0.2 x 0.09 x 0.08 m body box.
    inertia: [0.0034, 0.0054, 0.0080]
    # N, estimate: thrust-to-weight ~2.4.
    max_thrust: 21.0
    # N m, estimate: 2 rotors x 0.125 m arm x 2 N differential; yaw from rotor drag torque.
    max_moment: [0.5, 0.5, 0.1]
    # s, estimate for 8-inch propellers.
    motor_time_constant: 0.02
    # N s/m, estimate: spec top speed 20 m/s (72 km/h, S mode) at ~35 deg tilt: 0.907 * 9.81 * 0.70 / 20.
    drag_coefficient: 0.31
    # m/s, DJI spec: 20 m/s (S mode).
    max_speed: 20.0
    # deg, estimate (S mode).
    max_tilt_deg: 35.0
    # m, spec: 322 x 242 x 84 mm unfolded without propellers; half the diagonal with props ~0.25 m.
    radius: 0.25
