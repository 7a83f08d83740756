# @package _global_
# make demo: the whole pipeline at CPU scale (collect -> convert -> train -> eval), about 15 minutes on a
# 2-core laptop CPU, ending with the success table. A rerun reuses the stages already done.
#   vla pipeline experiment=demo            (= make demo)
# One task (pick up the red cup), 80 expert demos at 64x64 (3 in 4 with DART noise: the recipe of
# experiment tiny_dart_cup, the first learned policy to succeed in closed loop), the tiny keypoint
# policy, 20 eval episodes on seeds from 100000 (disjoint from the demos' seeds 0..79).
name: demo
root: data/demo
stages:
  - collect:
      task: pick_red_cup
      episodes: 80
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
      repo_id: local/vla_demo
      seed: 0
  - train:
      policy: tiny
      dataset: ${root}/lerobot
      out: ${root}/tiny
      steps: 6000
      batch_size: 64
      val_episodes: 4
      save_every: 2000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny
      task: pick_red_cup
      episodes: 20
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      out: ${root}/eval
