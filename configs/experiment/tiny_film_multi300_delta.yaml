# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_2core (FiLM, threads=2, 18,000 updates in 53.3 min:
# 31/500 open loop, 59/500 with the temporal ensemble m=0.1) with delta action tokens. The action-error
# probe (scripts/probe_action_error.py) found that policy's waist predictions worse than holding the joint
# still (waist pitch 0.0885 rad against 0.0386; 0.142 against 0.025 at chunk step 0), with a heavy tail:
# absolute joint-position tokens make it rebuild each joint's position from the state through a 256-way
# classifier. With policy.action_frame=delta each token is a_k - s (the chunk relative to the observed
# joint positions), bins per chunk step and DOF over the training chunks' min/max: holding still is one
# bin, and step 0's bins are 0.0014 rad wide on average against 0.0077 for absolute tokens (the right arm,
# hand and waist).
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_delta
# Everything as tiny_film_multi300_2core (the same 1,000-episode dataset, tiny, head=tokens, frozen MiniLM,
# FiLM, aux_target_weight 1.0, aux_language=false, batch 64, seed 0, threads=2, 18,000 updates, lr 3e-4)
# except policy.action_frame=delta. Planned in session 24, before it ran. Eval: greedy, 100 episodes per
# task on the test seeds from 100000, the temporal ensemble m=0.1 first (the best executor), then open
# loop, then held-out paraphrases and randomized with the ensemble.
name: tiny_film_multi300_delta
root: data/experiments/tiny_film_multi300_delta
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.action_frame: delta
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
      seed: 0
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
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1
