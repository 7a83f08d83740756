# @package _global_
# Language-encoder ablation (issue 5): act_cpu with the hashed-token encoder instead of frozen MiniLM,
# evaluated on the held-out paraphrases (configs/paraphrases/heldout.yaml) like act_cpu's heldout eval.
#   vla pipeline experiment=act_cpu only=[collect,convert]   (the shared dataset)
#   vla pipeline experiment=act_cpu_hash
name: act_cpu_hash
root: data/experiments/act_cpu_hash
stages:
  - train:
      policy: act
      policy.language: hash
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
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/heldout_paraphrases
