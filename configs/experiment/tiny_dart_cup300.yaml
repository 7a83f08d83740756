# @package _global_
# tiny_dart_cup with 300 DART demos (seeds 0..299, the first 120 identical to act_dart_cup's) and
# 16,000 updates at batch 64: does more data move the closed-loop success of the keypoint policy?
#   vla pipeline experiment=tiny_dart_cup300        (about 45 min on 2 cores)
name: tiny_dart_cup300
root: data/experiments/tiny_dart_cup300
stages:
  - collect:
      task: pick_red_cup
      episodes: 300
      seed: 0
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes
  - convert:
      raw: ${root}/episodes
      out: ${root}/lerobot
      repo_id: local/tiny_dart_cup300
      seed: 0
  - train:
      policy: tiny
      policy.head: continuous
      dataset: ${root}/lerobot
      out: ${root}/tiny_continuous
      steps: 16000
      batch_size: 64
      val_episodes: 20
      val_every: 4000
      save_every: 4000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_continuous
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 2
      out: ${root}/eval/tiny_continuous
  - eval:
      checkpoint: ${root}/tiny_continuous
      task: pick_red_cup
      condition: randomized
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/randomized
