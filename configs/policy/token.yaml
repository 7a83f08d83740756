# Action-token policy: ACT's encoders + transformer, 256 bins per DOF, parallel classification heads.
# Fields: vla/policies/token/config.py.
name: token
chunk_size: 10
cameras: [head, wrist]
action_norm: minmax
action_frame: absolute     # absolute | delta (chunk relative to the observed joint positions)
absolute_dofs: []          # with action_frame=delta: action indices kept absolute (0-2: the waist)
language: hash
language_model: openai/clip-vit-base-patch32
hash_buckets: 4096
aux_target_weight: 0.0     # > 0: auxiliary target-localization loss (vla/policies/target_aux.py; needs aux.target_xy)
backbone: small_cnn
pretrained_backbone: false
share_backbone: true
small_cnn_channels: [32, 64, 128, 128]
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
n_bins: 256
label_smoothing: 0.0
token_dim: 0               # > 0: factorized head (31 codes per query, one shared code -> bins Linear; fused loss)
