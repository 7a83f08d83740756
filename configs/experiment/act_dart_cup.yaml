# @package _global_
# Single-task DART probe: does noise injection at collection fix closed-loop drift?
#   vla pipeline experiment=act_dart_cup       (about 30 min on 2 cores)
# Collect: pick_red_cup, 120 episodes (seeds 0..119), 3 in 4 perturbed by DART noise (an OU process,
# std 0.05 rad, tau 0.3 s, on the waist and arms while the expert is in free space; the label stays the
# expert's action). Eval seeds from 100000 on, disjoint from training. Images 64x64.
name: act_dart_cup
root: data/experiments/act_dart_cup
stages:
  - collect:
      task: pick_red_cup
      episodes: 120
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
      repo_id: local/act_dart_cup
      seed: 0
  - train:
      policy: act
      policy.language: minilm
      dataset: ${root}/lerobot
      out: ${root}/act
      steps: 2500
      batch_size: 32
      val_episodes: 10
      val_every: 500
      save_every: 500
      seed: 0
  - eval:
      checkpoint: ${root}/act
      task: pick_red_cup
      condition: nominal
      episodes: 50
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 2
      out: ${root}/eval/nominal
