# @package _global_
# Issue 5, the multi-task ACT: act_cpu's policy and schedule (the CPU ACT config, frozen MiniLM, 7,500
# updates at batch 32) with the two changes that gave the tiny policy its closed-loop successes: DART demos
# and the auxiliary target-position loss (policy.aux_target_weight=1.0; ACT's head reads keypoints over its
# projected feature maps plus the instruction embedding, vla/policies/target_aux.py). Trained on
# tiny_aux_multi's dataset (600 DART demos of all five tasks, 563 successful ones kept), so that it sits
# side by side with tiny_aux_multi's tiny token policy on the same demos and test seeds.
#   vla pipeline experiment=tiny_aux_multi only=[collect,convert]   (the shared dataset)
#   vla pipeline experiment=act_aux_multi
# Planned in session 20; eval: 100 episodes per task on the test seeds from 100000.
# Not run yet: started in session 20 and stopped after a minute, when tiny_aux_multi's policy on the same
# demos scored 3/500; the session's remaining time went to testing whether that policy was under-trained
# (7/500 at twice the updates). ACT's 7,500 updates at batch 32 are 1.5 epochs of these 163,614 frames.
name: act_aux_multi
root: data/experiments/act_aux_multi
stages:
  - train:
      policy: act
      policy.language: minilm
      policy.aux_target_weight: 1.0
      dataset: data/experiments/tiny_aux_multi/lerobot
      out: ${root}/act
      steps: 7500
      batch_size: 32
      val_episodes: 25
      val_every: 2500
      save_every: 2500
      seed: 0
  - eval:
      checkpoint: ${root}/act
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/nominal
