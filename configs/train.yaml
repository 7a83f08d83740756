# vla train: behavior cloning on a LeRobot dataset. Options: vla/train/config.py (TrainConfig).
#   vla train policy=act dataset=data/lerobot/demo out=runs/act steps=2000 batch_size=32 seed=0
#   torchrun --nproc_per_node=2 -m vla.cli train ...   (DDP; effective batch = batch_size x 2)
defaults:
  - train_schema
  - policy: act
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

# The policy's chunk size and action normalization follow the run's (they must agree).
policy:
  chunk_size: ${chunk_size}
  action_norm: ${action_norm}

hydra:
  run: {dir: .}
  output_subdir: null
  job: {name: train, chdir: false}
