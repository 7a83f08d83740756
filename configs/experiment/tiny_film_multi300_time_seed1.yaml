# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_2core (the best multi-task recipe: 59/500 with seed 0,
# 17/500 with seed 1, the temporal ensemble m=0.1) with the episode time as an input (policy.time_input:
# the state MLP also reads timestamp / 10 s). The expert is a timed planner (segment durations jittered
# by 10%): where it pauses (closing the fingers, holding) or moves slowly (the minimum-jerk ends), the
# images and joint positions repeat while the next action changes, and a policy without the time can
# stall there. Most failures of the base are no_grasp (318/500, touched 295, grasped 92).
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_time_seed1
# Everything as tiny_film_multi300_2core_seed1 (the same dataset and policy config, 18,000 updates, batch
# 64, seed 1) except policy.time_input=true and threads=1: this seed and the other
# (tiny_film_multi300_time) train side by side, one core each. Eval: greedy with the temporal
# ensemble (m=0.1), the first 150 test episodes from seed 100000 (30 per task), against the base's
# 4/150 with this seed; the two seeds together against the base's 23/300.
# Planned in session 27, before it ran.
# Measured (session 27, 2-core machine, beside the seed-0 run, one core each):
#   train 18,000 updates in 56.1 min (5.3 updates/s); validation CE 1.005 (tiny_film_multi300_2core_seed1
#   1.014), target error 2.02 cm (2.00).
#   Closed loop, ensemble m=0.1, the first 150 test episodes: 4/150 (2.7%, CI 1.0-6.7%; box 4, the other
#   four tasks 0), as the base with this seed (4/150). no_grasp 116 (the base 126), knocked_over 28 (10),
#   stopped_short 1, dropped 1; the target was touched in 39 episodes (70) and grasped in 9 (12).
#   459 policy calls per episode, 3.0 ms p50; 7.1 min for the eval (the seed-0 run still training).
#   vla eval checkpoint=data/experiments/tiny_film_multi300_time_seed1/tiny_tokens_film task=all
#     condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_time_seed1/eval/nominal_ensemble0.1_150
#   The two seeds: 10/300 against the base's 23/300 (tiny_film_multi300_time has the reading).
name: tiny_film_multi300_time_seed1
root: data/experiments/tiny_film_multi300_time_seed1
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      policy.time_input: true
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/tiny_tokens_film
      steps: 18000
      batch_size: 64
      val_episodes: 50
      val_every: 4500
      save_every: 4500
      threads: 1
      seed: 1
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
