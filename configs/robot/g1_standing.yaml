# Unitree G1 with Dex3-1 hands standing on its feet: pelvis free, legs actuated (kp 1000, FACTS
# "Standing"). The policy still commands the 31 upper-body joints; the whole-body balance layer
# (vla.sim.balance) turns them into leg and waist targets that keep both feet in place and the centre of
# mass over the support polygon. A pelvis below fall_height or tilted past fall_tilt_deg ends the
# episode with failure mode `fell`.
name: g1_standing
fixed_base: false
pelvis_height: 0.793
leg_kp: 1000.0
leg_posture: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
home_posture: []  # [] = vla.sim.robots.DEFAULT_HOME_POSTURE
hand_capsule_collision: false
exclude_elbow_wrist: true
collisions: model  # limbs: no contacts inside one arm and hand (RobotConfig.collisions)
balance: wholebody
fall_height: 0.55
fall_tilt_deg: 45.0
