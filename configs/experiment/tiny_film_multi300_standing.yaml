# @package _global_
# Issue 8, the policy half: the best multi-task recipe (tiny_film_multi300_2core) trained on standing
# demonstrations and evaluated through the whole-body balance layer (robot=g1_standing: pelvis free, legs
# actuated, vla.sim.balance under the policy's 31 upper-body targets). The issue asks for a multi-task ACT
# policy within 15 points of the fixed-pelvis policy and falls at most 2%; ACT's multi-task policy scores
# 0/100 on the fixed pelvis (act_cpu), so this runs the best fixed-pelvis policy's recipe instead.
#   vla pipeline experiment=tiny_film_multi300_standing
# Planned before it ran (session 29): everything as tiny_aux_multi300's dataset and tiny_film_multi300_2core's
# train stage (1,000 DART demos from seeds 0..999 in two collects, tiny, head=tokens, frozen MiniLM, FiLM,
# aux_target_weight 1.0, 18,000 updates at batch 64, threads 2, seed 0), except robot=g1_standing in every
# stage. Eval: greedy with the temporal ensemble (m=0.1) on the first 150 test episodes (seeds
# 100000..100149, 30 per task), where the fixed-pelvis recipe scores 19/150, 4/150 and 8/150 with training
# seeds 0, 1 and 2 (31/450) and 14/150 at 27,000 updates. One training seed, so the comparison is read
# against that spread. Added while it trained, before any eval: the other 350 test episodes (seeds
# 100150..100499), so that all 500 compare with the fixed-pelvis recipe's 59/500 (seed 0, 18,000 updates)
# and 44/500 (27,000 updates).
# Measured (session 29, 2-core AMD EPYC; a probe script shared the CPU during part of the training):
#   collect 654 + 571 s; the standing expert kept 408/500 and 410/500, 818 in all (fixed pelvis: 941). It
#   fell in 46 of the 1,000 episodes: 45 of the 750 with DART noise (6.0%), 1 of the 250 without (0.4%);
#   the falls come 1.7-9.2 s in; the one traced (seed 233) tips backward after a fast backward waist-pitch
#   swing in the reach and never recovers.
#   convert 1,101 s (818 episodes, 255,283 frames); train 38.6 min (2,319 s, 18,000 updates, 768 train / 50
#   validation episodes) + 81 s of set-up; validation CE 1.048 (fixed pelvis: 1.047), target error 2.24 cm
#   (2.12).
#   The first 150, through the balance layer: 2/150 (1.3%, CI 0.4-4.7%; box 2), fell 1 (0.7%), knocked_over
#     42, no_grasp 95, stopped_short 7, timeout 2, wrong_object 1; touched 93, grasped 6 (fixed pelvis,
#     seed 0: 19/150, grasped 27); 461 policy calls per episode, 1.9 ms p50.
#   The other 350: 12/350 (3.4%, CI 2.0-5.9%; box 11, move cup 1), fell 3.
#   All 500: 14/500 (2.8%, CI 1.7-4.6%; box 13, move cup 1) against the fixed-pelvis recipe's 59/500
#     (11.8%, CI 9.3-14.9%): 9.0 points below. Fell 4/500 (0.8%, CI 0.3-2.0%); wrong_object 4 (0.8%);
#     no_grasp 337, knocked_over 122; touched 292, grasped 29 (fixed pelvis: 295 and 92).
# Both of the issue's numbers hold for this policy (within 15 points, falls at most 2%), but the fixed-pelvis
# policy they are measured against is itself far from issue 5's targets, and the issue asks for ACT.
name: tiny_film_multi300_standing
root: data/experiments/tiny_film_multi300_standing
stages:
  - collect:
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      task: all
      episodes: 500
      seed: 0
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_a
  - collect:
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      task: all
      episodes: 500
      seed: 500
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_b
  - convert:
      raw:
        - ${root}/episodes_a
        - ${root}/episodes_b
      out: ${root}/lerobot
      repo_id: local/tiny_film_multi300_standing
      seed: 0
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      dataset: ${root}/lerobot
      out: ${root}/tiny_tokens_film
      steps: 18000
      batch_size: 64
      val_episodes: 50
      val_every: 4500
      save_every: 4500
      threads: 2
      seed: 0
  - eval:
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.1_150
  - eval:
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 350
      seed: 100150
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_150to500
