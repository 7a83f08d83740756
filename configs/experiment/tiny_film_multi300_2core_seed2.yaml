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
