# @package _global_
# CPU reference experiment (issue 5): one multi-task ACT policy from 55 expert demos per task.
#   vla pipeline experiment=act_cpu            (about 2.5 h on 2 cores; reruns reuse finished stages)
# Collect seeds 0..274; every eval uses seeds from 100000 on, disjoint from training. Images 64x64.
# Train: the CPU ACT config (small CNN, dim_model 256) with the frozen MiniLM text encoder, sized to
# finish within 60 minutes on this 2-core machine; 25 of the 275 episodes are held out for validation.
name: act_cpu
root: data/experiments/act_cpu
stages:
  - collect:
      task: all
      episodes: 275
      seed: 0
      workers: 2
      sim.image_size: 64
      out: ${root}/episodes
  - convert:
      raw: ${root}/episodes
      out: ${root}/lerobot
      repo_id: local/act_cpu
      seed: 0
  - train:
      policy: act
      policy.language: minilm
      dataset: ${root}/lerobot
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
  - eval:
      checkpoint: ${root}/act
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/randomized
  - eval:
      checkpoint: ${root}/act
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/heldout_paraphrases
