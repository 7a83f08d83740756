# ACT (Zhao et al. 2023) at the CPU config: small_cnn backbone, dim_model 256. Fields: vla/policies/act/config.py.
# The published size is policy=act_full (resnet18, dim_model 512, dim_feedforward 3200).
name: act
chunk_size: 10
cameras: [head, wrist]
action_norm: minmax        # minmax | quantile (q01/q99)
action_frame: absolute     # absolute | delta (chunk relative to the observed joint positions)
absolute_dofs: []          # with action_frame=delta: action indices kept absolute (0-2: the waist)
language: hash             # hash | minilm | clip
language_model: openai/clip-vit-base-patch32
hash_buckets: 4096
aux_target_weight: 0.0     # > 0: auxiliary target-localization loss (vla/policies/target_aux.py; needs aux.target_xy)
backbone: small_cnn        # small_cnn | resnet18
pretrained_backbone: false
share_backbone: true
small_cnn_channels: [32, 64, 128, 128]   # stride 16: 4x4 tokens/camera at 64x64; add a 5th stage for 128x128
dim_model: 256
n_heads: 8
dim_feedforward: 1024
n_encoder_layers: 4
n_decoder_layers: 1
dropout: 0.1
pre_norm: false
activation: relu
camera_embedding: true
film: false                # true: the instruction modulates every small_cnn conv stage (FiLM)
use_vae: true
latent_dim: 32
n_vae_encoder_layers: 4
kl_weight: 10.0
