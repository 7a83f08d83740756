# @package _global_
# The small keypoint policy (policy=tiny, 0.54M params continuous / 1.74M tokens) on the DART cup demos:
# about 10x the training throughput of the CPU ACT config, so 8,000 updates at batch 64 (20 epochs)
# fit in 10 minutes. Greedy eval on seeds 100000.., disjoint from training.
#   vla pipeline experiment=act_dart_cup only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_dart_cup                          (about 30 min on 2 cores)
name: tiny_dart_cup
root: data/experiments/tiny_dart_cup
stages:
  - train:
      policy: tiny
      policy.head: continuous
      dataset: data/experiments/act_dart_cup/lerobot
      out: ${root}/tiny_continuous
      steps: 8000
      batch_size: 64
      val_episodes: 10
      val_every: 2000
      save_every: 2000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_continuous
      task: pick_red_cup
      episodes: 50
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 2
      out: ${root}/eval/tiny_continuous
  - train:
      policy: tiny
      policy.head: tokens
      dataset: data/experiments/act_dart_cup/lerobot
      out: ${root}/tiny_tokens
      steps: 8000
      batch_size: 64
      val_episodes: 10
      val_every: 2000
      save_every: 2000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens
      task: pick_red_cup
      episodes: 50
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 2
      out: ${root}/eval/tiny_tokens
