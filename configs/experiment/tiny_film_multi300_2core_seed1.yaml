# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_2core (the best multi-task policy, 59/500 with the
# temporal ensemble) trained again with another seed, to measure how far one training run's result is
# the recipe's. Every comparison in docs/results.md so far sets one training run against another, each
# with seed 0; the 150-episode comparisons of sessions 25 and 26 differ by 1 to 6 successes.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_2core_seed1
# Everything as tiny_film_multi300_2core (the same dataset and policy config, 18,000 updates, batch 64,
# threads=2 with nothing else on the machine) except seed=1, which changes the model init, the 50
# held-out episodes, the batch stream and the augmentation. Eval: greedy with the temporal ensemble
# (m=0.1), the 500 test episodes from seed 100000, as the base's 59/500.
# Planned in session 26, before it ran.
# Measured (session 26, 2-core machine, nothing else running; it ran 1.6x faster than in session 22):
#   train 18,000 updates in 33.6 min (9.0 updates/s; the base took 53.3 min at 5.7 in session 22);
#   validation CE 1.014 (the base 1.047), target error 2.00 cm (2.12).
#   Closed loop, ensemble m=0.1, the 500 test episodes: 17/500 (3.4%, CI 2.1-5.4%; box 17, the other four
#   tasks 0) against the base's 59/500 (11.8%, CI 9.3-14.9%): the CIs are apart. no_grasp 421 (318),
#   knocked_over 35 (70); the target was touched in 218 episodes (295) and grasped in 39 (92). On the
#   first 150: 4/150 against 19/150. 459 policy calls per episode, 2.1 ms p50; 13.5 min for the eval.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_2core_seed1/tiny_tokens_film task=all
#     condition=nominal episodes=500 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_2core_seed1/eval/nominal_ensemble0.1
#   The training seed alone moves this recipe's closed-loop success by a factor of 3.5, and the lower
#   validation CE goes with the lower success. So the base's 59/500 is in part that seed's luck, and
#   two single-seed training runs that differ by less than that cannot be ranked. Comparisons that
#   fine-tune one checkpoint (the DAgger rounds against their control) share the start and are less
#   exposed.
# Its 13,500-update checkpoint (added after the plan, the first 150 test episodes): 1/150 (CI 0.1-3.7%;
#   touched 71, grasped 1) against 4/150 at 18,000; seed 0 went 3/150 at 9,000 to 19/150 at 18,000. Both
#   seeds learn to close on the target late in the run.
name: tiny_film_multi300_2core_seed1
root: data/experiments/tiny_film_multi300_2core_seed1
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
      seed: 1
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1
  - eval:
      checkpoint: ${root}/tiny_tokens_film/checkpoints/013500
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_013500_150
