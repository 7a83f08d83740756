# @package _global_
# act_cpu with the auxiliary target-position loss (issue 5): the same multi-task ACT, data, schedule and seed,
# plus policy.aux_target_weight=1.0 (vla/policies/target_aux.py: keypoints over the projected feature maps of
# both cameras, with the instruction embedding, predict the instructed object's start position).
#   vla pipeline experiment=act_cpu only=[collect,convert]   (the shared dataset; its convert writes the
#                                                             aux.target_xy label since session 18)
#   vla pipeline experiment=act_aux_cpu
# Why: on "pick up the red cup" the same loss took the tiny token policy from 47/100 to 75/100
# (tiny_aux_cup); act_cpu scores 0/100 under nominal. Planned in session 19, not yet run: compare with
# act_cpu's own eval at the same seeds (100 episodes per task, seeds 100000..).
name: act_aux_cpu
root: data/experiments/act_aux_cpu
stages:
  - train:
      policy: act
      policy.language: minilm
      policy.aux_target_weight: 1.0
      dataset: data/experiments/act_cpu/lerobot
      out: ${root}/act
      steps: 7500
      batch_size: 32
      val_episodes: 25
      val_every: 1000
      save_every: 1000
      seed: 0
  - eval:
      checkpoint: ${root}/act
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal
