# @package _global_
# Issue 5's ablations on the best behaviour-cloned policy on this CPU: the token-head tiny policy of
# grpo_dart_cup (300 DART demos, 42/100 greedy on pick_red_cup with receding r = k = 10, its BC eval on
# the same seeds). Chunk execution: receding r in {1, 5} and ensemble m in {0.01, 0.1}; int8 dynamic
# quantization against fp32; the held-out paraphrases (never seen in training) with its hashed encoder.
# Needs grpo_dart_cup's BC checkpoint:  vla pipeline experiment=grpo_dart_cup only=[train]
#   vla pipeline experiment=tokens_cup_ablations          (100 episodes per variant, about 15 min)
# Measured (session 4): r=10 42/100, r=5 1/100, r=1 0/100, ensemble m=0.01 27/100, m=0.1 37/100,
# int8 28/100 (p50 3.23 ms against 4.29 fp32), held-out paraphrases 26/100.
name: tokens_cup_ablations
root: data/experiments/tokens_cup_ablations
stages:
  - eval:
      checkpoint: data/experiments/grpo_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      quantize: int8
      out: ${root}/int8
  - eval:
      checkpoint: data/experiments/grpo_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: receding
      executor.replan_interval: 1
      out: ${root}/receding_r1
  - eval:
      checkpoint: data/experiments/grpo_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: receding
      executor.replan_interval: 5
      out: ${root}/receding_r5
  - eval:
      checkpoint: data/experiments/grpo_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.01
      out: ${root}/ensemble_m0.01
  - eval:
      checkpoint: data/experiments/grpo_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/ensemble_m0.1
  - eval:
      checkpoint: data/experiments/grpo_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      instructions: heldout
      out: ${root}/heldout_paraphrases
