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
