# Tiny TinyVLA-like policy (tests, CPU demo). head: continuous | tokens. Fields: vla/policies/tiny/config.py.
name: tiny
head: continuous
chunk_size: 10
cameras: [head, wrist]
action_norm: minmax
action_frame: absolute     # absolute | delta (chunk relative to the observed joint positions)
absolute_dofs: []          # with action_frame=delta: action indices kept absolute (0-2: the waist)
language: hash
language_model: openai/clip-vit-base-patch32
hash_buckets: 4096
aux_target_weight: 0.0     # > 0: auxiliary target-localization loss (vla/policies/target_aux.py; needs aux.target_xy)
aux_language: false        # true: the auxiliary head also reads the instruction embedding (multi-task)
film: false                # true: the instruction embedding modulates the conv stages (FiLM, multi-task)
time_input: false          # true: the state MLP also reads the episode time (timestamp, s)
time_scale: 10.0           # seconds that map to 1.0 of the time input
channels: [16, 32, 64, 64]
keypoints: 32
state_hidden: 64
lang_dim: 64
hidden_dim: 256
n_layers: 2
token_dim: 16
n_bins: 256
label_smoothing: 0.0
dropout: 0.0
