# Unitree G1 with Dex3-1 hands, pelvis fixed in place (free joint deleted), legs held at a standing
# posture by their position actuators. The policy commands the 31 upper-body joints.
name: g1_fixed
fixed_base: true
pelvis_height: 0.793
leg_kp: 500.0
leg_posture: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
home_posture: []  # [] = vla.sim.robots.DEFAULT_HOME_POSTURE
hand_capsule_collision: false
exclude_elbow_wrist: true
collisions: model  # limbs: no contacts inside one arm and hand (RobotConfig.collisions)
balance: none
