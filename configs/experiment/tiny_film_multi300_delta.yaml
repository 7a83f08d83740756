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
# Measured (session 24, 2-core machine): 18,000 updates in 56.1 min (3,368 s; a 30 s probe ran beside it
# at update 4,500). Validation CE 1.390 and accuracy 0.614 (finer bins: not comparable with absolute
# tokens' 1.047 and 0.712), target error 2.13 cm (2.12).
# Held-out action error (scripts/probe_action_error.py, the run's 50 validation episodes, radians):
#   0.0125 against tiny_film_multi300_2core's 0.0218 (holding still: 0.0285); waist 0.0244 (0.0594),
#   right arm 0.0322 (0.0550), right hand 0.0102 (0.0161); slots more than twice as wrong as holding
#   still 0/230 (26/230); waist pitch 0.0254 (0.0885), at chunk step 0 0.0191 (0.142; holding 0.0252).
#   Already at update 4,500: 0.0152 against 0.0276.
#   .venv/bin/python scripts/probe_action_error.py --dataset data/experiments/tiny_aux_multi300/lerobot
#     --val-episodes 50 --checkpoint data/experiments/tiny_film_multi300_delta/tiny_tokens_film/checkpoints/018000
#     --checkpoint data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
# Closed loop, greedy, test seeds 100000.., 100 per task: far worse.
#   ensemble m=0.1: 6/500 (1.2%, CI 0.6-2.6%; box 4, move box 2, the rest 0; no_grasp 457,
#     knocked_over 31, stopped_short 3, timeout 3, wrong_object 0; 466 calls per episode, 4.1 ms p50)
#     against 59/500. It touches its target in 128 episodes (tiny_film_multi300_2core: 295) and grasps
#     it in 8 (92).
#   open loop: 6/500 (CI 0.6-2.6%; box 6; no_grasp 465, knocked_over 26) against 31/500; touched 85
#     (400), grasped 9 (64).
# Why: beside the expert on the same test seeds it follows the expert as closely as the absolute policy
# for the first 60 steps, then drifts away, and its waist runs to the joint limits (roll and pitch
# -0.52 rad): each chunk moves the joints relative to where the last one left them, and nothing pulls a
# joint back to where the demonstrations keep it. scripts/probe_drift.py, 5 episodes from seed 100000,
# ensemble m=0.1, mean |state - expert| over the waist and right arm at steps 30/60/120/240, rad:
# delta 0.075/0.111/0.323/0.386, tiny_film_multi300_2core 0.090/0.117/0.181/0.121; the waist ends at
# its limit in 2 of 5 episodes (1 of 5); final |roll|, |pitch| 0.357, 0.383 (0.270, 0.140).
#   .venv/bin/python scripts/probe_drift.py --episodes 5
#     --checkpoint data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
#     --checkpoint data/experiments/tiny_film_multi300_delta/tiny_tokens_film/checkpoints/018000 Its held-out-paraphrase and randomized
# evals (planned) gave way to tiny_film_multi300_delta_waist.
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
