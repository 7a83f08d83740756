# ACT at the published size (lerobot's ACTPolicy defaults): resnet18, dim_model 512, dim_feedforward 3200.
defaults:
  - act
  - _self_
backbone: resnet18
dim_model: 512
dim_feedforward: 3200
