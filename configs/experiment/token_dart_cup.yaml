# @package _global_
# Issue 6 on CPU: the action-token policy behavior-cloned on the act_dart_cup demos, then GRPO on
# pick_red_cup task success, each evaluated greedily on the same 100 seeds (100000..100099), disjoint
# from every training rollout (collect seeds 0..119, GRPO group seeds >= 1,000,000).
#   vla pipeline experiment=act_dart_cup only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=token_dart_cup
name: token_dart_cup
root: data/experiments/token_dart_cup
stages:
  - train:
      policy: token
      dataset: data/experiments/act_dart_cup/lerobot
      out: ${root}/token
      steps: 2500
      batch_size: 32
      val_episodes: 10
      val_every: 500
      save_every: 500
      seed: 0
  - eval:
      checkpoint: ${root}/token
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/bc
  - grpo:
      checkpoint: ${root}/token
      task: pick_red_cup
      out: ${root}/grpo
      iterations: 20
      groups: 8
      group_size: 8
      temperature: 1.0
      workers: 2
      sim.image_size: 64
      seed: 0
  - eval:
      checkpoint: ${root}/grpo
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/grpo
