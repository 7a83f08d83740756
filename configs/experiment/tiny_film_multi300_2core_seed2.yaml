# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_2core (the best multi-task recipe) trained with a third
# seed. Seeds 0 and 1 score 19/150 and 4/150 on the first 150 test episodes (59/500 and 17/500 on all
# 500), so one seed's result says little about the recipe; a third tells the spread better, and the
# recipe's comparisons (tiny_film_multi300_time: 6/150 and 4/150 with seeds 0 and 1) need it.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_2core_seed2
# Everything as tiny_film_multi300_2core_seed1 (the same dataset and policy config, 18,000 updates, batch
# 64, threads=2) except seed=2. Eval: greedy with the temporal ensemble (m=0.1), the first 150 test
# episodes from seed 100000 (30 per task).
# Planned in session 27, before it ran.
# Measured (session 27, 2-core machine, nothing else running): train 18,000 updates in 40.3 min;
#   validation CE 1.006 (seed 0 1.047, seed 1 1.014), target error 1.75 cm.
#   Closed loop, ensemble m=0.1, the first 150 test episodes: 8/150 (5.3%, CI 2.7-10.2%; box 8, the other
#   four tasks 0); no_grasp 109, knocked_over 30, stopped_short 3; the target was touched in 50 episodes
#   and grasped in 13.
#   460 policy calls per episode, 2.5 ms p50; 4.8 min for the eval.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_2core_seed2/tiny_tokens_film task=all
#     condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_2core_seed2/eval/nominal_ensemble0.1_150
#   Seeds 0, 1 and 2 of this recipe: 19/150, 4/150 and 8/150 (31/450, CI 4.9-9.6%). The recipe's
#   mean is nearer 7% than seed 0's 12.7%; its time-input variant's 10/300 is within that spread.
name: tiny_film_multi300_2core_seed2
root: data/experiments/tiny_film_multi300_2core_seed2
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/tiny_tokens_film
      steps: 18000
      batch_size: 64
      val_episodes: 50
      val_every: 4500
      save_every: 4500
      threads: 2
      seed: 2
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_150
