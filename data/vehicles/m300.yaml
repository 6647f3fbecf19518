# DJI Matrice 300 RTK class pursuer with an H20T gimbal camera and a net gun (paper section VI-B).
# Included by scenarios as `includes: [../vehicles/m300.yaml]`; the values land in pursuers.vehicle.
# Sources: DJI M300 RTK specifications (dji.com/matrice-300/specs) where a value is published; the
# rest are engineering estimates from the published geometry, marked "estimate".
pursuers:
  vehicle:
    name: m300
    # kg. DJI spec: 6.3 kg with two TB60 batteries; + H20T 0.828 kg (DJI H20T spec) + net gun and
    # Zigbee/Manifold-2G payload ~0.9 kg (estimate) = 8.0 kg (spec max take-off weight 9 kg).
    mass: 8.0
    # kg m^2, estimate: four 0.6 kg motor/propeller/arm assemblies at the 895 mm diagonal wheelbase
    # (spec) as point masses (Jxx = Jyy = 4 * 0.6 * 0.316^2 = 0.24, Jzz = 0.48) plus a 4.6 kg
    # 0.35 x 0.35 x 0.2 m central body as a box (0.06 / 0.06 / 0.09).
    inertia: [0.30, 0.30, 0.57]
    # N, estimate: thrust-to-weight 2.0 at 8 kg (large 21-inch props; MTOW 9 kg with margin).
    max_thrust: 157.0
    # N m, estimate: roll/pitch = 2 rotors x 0.316 m arm x 12 N differential thrust; yaw = rotor
    # drag torque ~ 0.02 m x total thrust at hover (reaction-torque coefficient, estimate).
    max_moment: [7.5, 7.5, 1.6]
    # s, estimate: first-order time constant of large (21-inch) propellers' thrust response.
    motor_time_constant: 0.05
    # N s/m, estimate: linear drag fitted so that the spec's 23 m/s top speed is reached at ~35 deg tilt:
    # D = m g tan(35 deg) / 23 = 8.0 * 9.81 * 0.70 / 23 = 2.4.
    drag_coefficient: 2.4
    # m/s, below the spec's 23 m/s (S mode) and 17 m/s (P mode): what the pursuit planner may ask for.
    max_speed: 15.0
    # deg, estimate: P-mode tilt limit of DJI enterprise airframes (~25-35 deg).
    max_tilt_deg: 30.0
    # m, half the 895 mm diagonal wheelbase plus a 21-inch propeller radius (0.27 m): 0.72 m.
    radius: 0.72
