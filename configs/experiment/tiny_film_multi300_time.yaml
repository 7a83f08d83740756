# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_2core (the best multi-task recipe: 59/500 with seed 0,
# 17/500 with seed 1, the temporal ensemble m=0.1) with the episode time as an input (policy.time_input:
# the state MLP also reads timestamp / 10 s). The expert is a timed planner (segment durations jittered
# by 10%): where it pauses (closing the fingers, holding) or moves slowly (the minimum-jerk ends), the
# images and joint positions repeat while the next action changes, and a policy without the time can
# stall there. Most failures of the base are no_grasp (318/500, touched 295, grasped 92).
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_time
# Everything as tiny_film_multi300_2core (the same dataset and policy config, 18,000 updates, batch
# 64, seed 0) except policy.time_input=true and threads=1: this seed and the other
# (tiny_film_multi300_time_seed1) train side by side, one core each. Eval: greedy with the temporal
# ensemble (m=0.1), the first 150 test episodes from seed 100000 (30 per task), against the base's
# 19/150 with this seed; the two seeds together against the base's 23/300.
# Planned in session 27, before it ran.
# Measured (session 27, 2-core machine, the two seeds side by side on one core each):
#   train 18,000 updates in 60.2 min (5.0 updates/s); validation CE 1.013 (tiny_film_multi300_2core 1.047),
#   action error 0.0243 (0.0269), target error 2.08 cm (2.12).
#   Closed loop, ensemble m=0.1, the first 150 test episodes: 6/150 (4.0%, CI 1.8-8.5%; cup 3, box 3, the
#   other three tasks 0) against the base's 19/150 (CI 8.3-18.9%). knocked_over 66 (the base 30), no_grasp
#   68 (88), stopped_short 9, dropped 1; the target was touched in 131 episodes (95) and grasped in 14
#   (27). 447 policy calls per episode, 2.4 ms p50; 4.3 min for the eval.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_time/tiny_tokens_film task=all
#     condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_time/eval/nominal_ensemble0.1_150
#   With seed 1 (tiny_film_multi300_time_seed1) 4/150: the two seeds 10/300 (3.3%, CI 1.8-6.0%) against
#   the base's 23/300 (7.7%, CI 5.2-11.2%). The time input lowers the validation error with both seeds and
#   does not help in closed loop. With seed 0 the policy touches the target more often and knocks it over
#   more, closing on it half as often; with seed 1 it touches it less. Where the policy is late, the time
#   says the expert would already be closing or lifting, and the policy follows the clock there.
name: tiny_film_multi300_time
root: data/experiments/tiny_film_multi300_time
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
      seed: 0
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
