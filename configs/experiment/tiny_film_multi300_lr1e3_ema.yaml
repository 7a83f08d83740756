# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_2core (FiLM, threads=2, 18,000 updates in 53.3 min:
# 31/500 open loop, 59/500 with the temporal ensemble m=0.1) trained with a 3.3x higher learning rate and
# an exponential moving average of the weights. That run underfits (train CE 1.03, validation 1.05, both
# still falling at 4.3 epochs) and the 60 minutes allow no more updates, so the question is whether
# larger steps fit more in the same updates, and whether averaged weights (as diffusion_policy and
# robomimic evaluate) act more precisely in closed loop.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_lr1e3_ema
# Everything as tiny_film_multi300_2core (the same 1,000-episode dataset, tiny, head=tokens, frozen MiniLM,
# FiLM, aux_target_weight 1.0, aux_language=false, batch 64, seed 0, threads=2, 18,000 updates, warmup 100
# and cosine to 0.1x) except lr 1e-3 (was the default 3e-4) and ema=true (decay 0.999; checkpoints,
# validation and eval use the averaged weights). Planned in session 23, before it ran. The same seed gives
# the same batches, so the first updates compare step for step with tiny_film_multi300_2core's train loss.
# Eval: greedy, 100 episodes per task on the test seeds from 100000, with the temporal ensemble m=0.1 first
# (tiny_film_multi300_2core's best executor), then held-out paraphrases and randomized with it, then open
# loop.
# Measured (session 23, 2-core machine, nothing else running during training): 18,000 updates in 49.9 min
# (a first `vla train ... stop_after=1500` of 215.8 s to compare the loss early, then the pipeline resumed
# it exactly: 2,777 s for the other 16,500). Faster fitting by the usual measures: train CE 1.44 against
# 1.66 at updates 500-750 (the same batches), then a hair above it from update 4,000; validation accuracy
# 0.724 (tiny_film_multi300_2core: 0.712), target error 1.73 cm (2.12), validation CE 1.069 (1.047).
# Closed loop, greedy, test seeds 100000.., 100 per task:
#   ensemble m=0.1: 9/500 (1.8%, CI 0.9-3.4%; cup 5, box 4, bottle 0, moves 0; no_grasp 364,
#     knocked_over 116, stopped_short 10, timeout 1, wrong_object 0; 452 calls per episode, 3.2 ms p50)
#     against tiny_film_multi300_2core's 59/500
#   open loop: 1/500 (CI 0.0-1.1%; move box 1; knocked_over 326, no_grasp 161, wrong_object 5) against 31/500
# Its held-out-paraphrase and randomized evals (planned) gave way to open loop and the unaveraged weights.
# Why: scripts/probe_action_error.py (held-out frames, radians): mean joint error 0.0312 against 0.0218
# (holding the current state: 0.0285), waist 0.117 against 0.059 rad, (chunk step, joint) slots more than
# twice as wrong as holding still 41 against 26 of 230; the unaveraged weights 0.0313: the learning rate
# did it, not the averaging. In closed loop the unaveraged weights (ensemble m=0.1) score 6/500 (CI 0.6-2.6%;
# cup 3, box 3; no_grasp 369, knocked_over 112), as the averaged ones' 9/500.
#   .venv/bin/python scripts/probe_action_error.py --dataset data/experiments/tiny_aux_multi300/lerobot
#     --val-episodes 50 --checkpoint data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
#     --checkpoint data/experiments/tiny_film_multi300_lr1e3_ema/tiny_tokens_film/checkpoints/018000
#     --checkpoint data/experiments/tiny_film_multi300_lr1e3_ema/unaveraged/018000
name: tiny_film_multi300_lr1e3_ema
root: data/experiments/tiny_film_multi300_lr1e3_ema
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
      lr: 1.0e-3
      ema: true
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
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.1
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/nominal
  # the EMA ablation without training twice: the run's own (unaveraged) weights, written by
  #   .venv/bin/python scripts/unaveraged.py ${root}/tiny_tokens_film/checkpoints/018000 ${root}/unaveraged
  - eval:
      checkpoint: ${root}/unaveraged/018000
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/unaveraged_nominal_ensemble0.1
