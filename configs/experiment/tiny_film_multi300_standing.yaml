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
name: tiny_film_multi300_standing
root: data/experiments/tiny_film_multi300_standing
stages:
  - collect:
      robot: g1_standing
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
