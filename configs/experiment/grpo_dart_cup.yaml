# @package _global_
# Issue 6 on CPU: GRPO on pick_red_cup task success, starting from the token-head tiny policy
# behavior-cloned on the DART cup demos (experiment tiny_dart_cup). Both checkpoints are evaluated
# greedily on the same 100 seeds (100000..100099), disjoint from every training rollout (collect seeds
# 0..119; GRPO group seeds >= 1,000,000).
#   vla pipeline experiment=act_dart_cup only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_dart_cup                          (the BC checkpoints)
#   vla pipeline experiment=grpo_dart_cup
# Status (session 3): the tiny_tokens start scores 4/50 greedy, below the 20-80% issue 6 starts from;
# a first run sampled 1 success in its 64 iteration-1 rollouts at T=1 and was stopped. A better start
# (the 300-demo recipe of tiny_dart_cup300 with the token head) is the next step.
name: grpo_dart_cup
root: data/experiments/grpo_dart_cup
stages:
  - grpo:
      checkpoint: data/experiments/tiny_dart_cup/tiny_tokens
      task: pick_red_cup
      out: ${root}/grpo
      iterations: 20
      groups: 8
      group_size: 8
      temperature: 1.0
      lr: 5.0e-05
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
      video: true
      video_episodes: 2
      out: ${root}/eval/grpo
  - eval:
      checkpoint: data/experiments/tiny_dart_cup/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/bc
