# @package _global_
# CPU reference experiment (issue 5): the action-token policy by behavior cloning on the act_cpu demos.
#   vla pipeline experiment=act_cpu only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=token_cpu                         (about 1.5 h on 2 cores)
# Same data, encoders and training budget as act_cpu; greedy (argmax) tokens in eval.
name: token_cpu
root: data/experiments/token_cpu
stages:
  - train:
      policy: token
      policy.language: minilm
      dataset: data/experiments/act_cpu/lerobot
      out: ${root}/token
      steps: 7500
      batch_size: 32
      val_episodes: 25
      val_every: 1000
      save_every: 1000
      seed: 0
  - eval:
      checkpoint: ${root}/token
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/nominal
