# @package _global_
# Issue 5 on CPU, multi-task: does the best recipe (tiny_film_multi300_2core) gain from more updates?
# At 18,000 updates its training and validation CE stay close and are still falling (it underfits), and
# 60 minutes of this CPU give the five-task policy about a fifth of the updates per task that the
# single-task cup policy (75/100) had. Session 28 made the tiny token head's loss cheaper (the fused
# linear + cross-entropy, vla/policies/linear_ce.py: the same loss and gradients), so 1.5x the updates
# may now fit in about the issue's 60 minutes.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_27k
# Everything as tiny_film_multi300_2core (the same 1,000-episode dataset and policy config, batch 64,
# threads=2 with nothing else running, seed 0) except 27,000 updates (its cosine schedule spans them);
# validation and checkpoints every 6,750. Eval: greedy with the temporal ensemble (m=0.1), the first
# 150 test episodes from seed 100000 (30 per task), as the recipe's three seeds were scored there:
# 19/150, 4/150 and 8/150 (31/450, 6.9%).
# Planned in session 28, before it ran. Added while it trained, before any eval: the other 350 of the 500
# test episodes (seeds 100150..100499), so that with the first 150 it compares with the 2core run's 59/500.
# Measured (session 28, 2-core machine, nothing else running; the dataset rebuilt from the same seeds, the
#   expert again keeping 941 of 1,000): train 27,000 updates in 60.6 min (3,633 s, 7.4 updates/s on
#   average, 9.3 in the first 5,000; 96 s of set-up and frame cache before them). Validation CE 1.106,
#   1.032, 1.002 and 0.992 at steps 6750, 13500, 20250 and 27000 (tiny_film_multi300_2core: 1.047 at
#   18,000; seeds 1 and 2 1.014 and 1.006); target error 2.03 cm (2.12).
#   Closed loop, ensemble m=0.1 (433 policy calls per episode, 2.4 ms p50):
#   the first 150 test episodes: 14/150 (9.3%, CI 5.6-15.1%; cup 7, box 7; knocked_over 45, no_grasp 71,
#     timeout 10, stopped_short 9, wrong_object 1; touched 100, grasped 26) against 19/150, 4/150 and
#     8/150 for the 18,000-update recipe's seeds 0, 1 and 2;
#   vla eval checkpoint=data/experiments/tiny_film_multi300_27k/tiny_tokens_film task=all condition=nominal
#     episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble executor.m=0.1
#     out=data/experiments/tiny_film_multi300_27k/eval/nominal_ensemble0.1_150
#   the other 350 (seeds 100150..100499, the same command with episodes=350 seed=100150
#     out=.../nominal_ensemble0.1_150to500): 30/350 (8.6%, CI 6.1-12.0%; cup 7, box 15, bottle 1, move cup
#     5, move box 2; no_grasp 187, knocked_over 90, stopped_short 34, timeout 8, dropped 1);
#   all 500: 44/500 (8.8%, CI 6.6-11.6%; cup 14, box 22, bottle 1, move cup 5, move box 2; wrong_object 1,
#     0.2%) against tiny_film_multi300_2core's 59/500 (11.8%, CI 9.3-14.9%) and its seed 1's 17/500.
# 1.5x the updates lower the validation CE and do not raise closed-loop success: within the spread of the
# 18,000-update recipe's seeds (3.4% to 12.7%), as every CE gain on this dataset so far.
name: tiny_film_multi300_27k
root: data/experiments/tiny_film_multi300_27k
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
      steps: 27000
      batch_size: 64
      val_episodes: 50
      val_every: 6750
      save_every: 6750
      threads: 2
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
  - eval:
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
