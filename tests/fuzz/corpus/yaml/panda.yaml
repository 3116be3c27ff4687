# The Franka Emika Panda with the Franka hand, for robot/ (read by affctx::arm::load_arm_model; every key of `arm:`
# is optional and defaults to these same values, see robot/arm_model.h). Metres and radians; base frame z up.
# Sources: Franka's control-parameter documentation (modified / Craig DH: frame i = RotX(alpha) TransX(a)
# RotZ(q_i + theta_offset) TransZ(d) after frame i-1), Peter Corke's Robotics Toolbox model models.DH.Panda (tool).
arm:
  name: panda
  joints:
    - {a: 0.0,     d: 0.333, alpha: 0.0,                 theta_offset: 0.0, limits: [-2.8973, 2.8973], max_velocity: 2.175}
    - {a: 0.0,     d: 0.0,   alpha: -1.5707963267948966, theta_offset: 0.0, limits: [-1.7628, 1.7628], max_velocity: 2.175}
    - {a: 0.0,     d: 0.316, alpha: 1.5707963267948966,  theta_offset: 0.0, limits: [-2.8973, 2.8973], max_velocity: 2.175}
    - {a: 0.0825,  d: 0.0,   alpha: 1.5707963267948966,  theta_offset: 0.0, limits: [-3.0718, -0.0698], max_velocity: 2.175}
    - {a: -0.0825, d: 0.384, alpha: -1.5707963267948966, theta_offset: 0.0, limits: [-2.8973, 2.8973], max_velocity: 2.61}
    - {a: 0.0,     d: 0.0,   alpha: 1.5707963267948966,  theta_offset: 0.0, limits: [-0.0175, 3.7525], max_velocity: 2.61}
    - {a: 0.088,   d: 0.0,   alpha: 1.5707963267948966,  theta_offset: 0.0, limits: [-2.8973, 2.8973], max_velocity: 2.61}
  # The fixed link from joint 7 to the flange.
  flange: {a: 0.0, d: 0.107, alpha: 0.0}
  # The TCP in the flange frame: 0.1034 m out (the Franka hand), turned -pi/4 about z, so that in the TCP frame z is
  # the approach direction and y the direction the fingers close along. rpy: fixed-axis roll, pitch, yaw.
  tool: {translation: [0.0, 0.0, 0.1034], rpy: [0.0, 0.0, -0.7853981633974483]}
  # (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4)
  ready: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
