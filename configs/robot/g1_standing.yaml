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
# Waist yaw, roll, pitch speed bound (rad/s) of the balance layer; the expert plans within it (the fixed
# pelvis allows 2.0). A fast waist-pitch swing late in the bottle's "over" segment made the layer shift
# the pelvis 7 cm back in 0.4 s and the hand hit the bottle's top: pick_green_bottle 5/10 at 2.0 rad/s,
# 9/10 at 0.5, 1/10 at 0.25 (too slow to reach the grasp in time). 50 episodes per task at 0.5 (2.0):
# bottle 45 (26), move_box_right 45 (44), pick_red_cup 44 (50), pick_blue_box 50 (50), move_cup_left
# 47 (50); falls 1 (2).
waist_max_velocity: [0.5, 0.5, 0.5]
# Ankle strategy of the balance layer ([kp, kd] on the measured pelvis pitch and rate, vla.sim.balance;
# [0, 0]: off). Measured at [1.5, 0.1] against off (scripts/bench_expert.py --robot g1_standing
# --conditions nominal, with --robot-set 'ankle_feedback=[1.5,0.1]' for on):
# - the clean expert, --episodes 50: 246/250 against 247/250, no falls either way (cup 50, box 50,
#   bottle 49, move_cup 50, move_box 47 against 48);
# - under DART-like action noise in every episode (--episodes 60 --seed 1000 --noise std=0.05, 300
#   episodes): falls 8/300 (2.7%, CI 1.4-5.2%) against 27/300 (9.0%, CI 6.3-12.8%), successes 216
#   against 218;
# - 0.3 s pushes on the torso, the first falling force in steps of 10 N: forward 120 N against 110,
#   backward 50 against 50 (45 N: off falls, on stands), sideways 80 against 90.
# Off by default: held at a sideways lean with the right arm forward (waist roll 0.3 rad, right shoulder
# pitch -0.8, commanded as one step from home) the layer without it tips backward and falls after 61
# control steps, and [1.5, 0.1] falls sooner, after 41 (kd 0.3 stands, kd 0.1 falls: gains near the edge).
# The ankle strategy is not yet a robust fix for that backward tip.
ankle_feedback: [0.0, 0.0]
# Arm yield of the balance layer (m, vla.sim.balance; 0: off): while the measured centre of pressure of
# the feet is within this distance of the support polygon's edge, an arm (and its hand) that touches the
# table or an object stops pressing. Without it, act_film_multi300_standing_chunk50 fell in 40 of 500
# episodes, 34 of them in the bottle's reach; in the two traced (seeds 100002, 100007) a wrist or thumb
# pressed 40-50 N on the knocked-over bottle until the robot tipped back over its heels. Measured on that policy (the first 150 test seeds, temporal ensemble
# m=0.1): 0 (off) 34/150 with 17 falls, 0.02 45/150 with 1 fall, 0.03 47/150 with none; on all 500 test
# seeds at 0.03, 170/500 with no falls against 144/500 with 40 off. The clean expert
# (scripts/bench_expert.py --robot g1_standing --conditions nominal --episodes 50): 246/250 at 0.03, no
# falls (cup 50, box 50, bottle 48, move_cup 50, move_box 48), against 247/250 off; the yield acts in 193
# of its 250 episodes (in the three checked, cup, box and bottle seeds 0-2: the left arm alone, resting on
# the table, for 0-12 steps from step 26-29), so demonstrations collected with it differ from those collected without it. The measurements
# above this one, and every dataset and policy before session 37, are without it (robot.arm_yield_margin=0).
arm_yield_margin: 0.03
