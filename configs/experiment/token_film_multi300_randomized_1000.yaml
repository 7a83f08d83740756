# @package _global_
# Issue 5: the token policy by behavior cloning at 60% nominal. token_film_multi300_randomized_mix (the
# factorized token head on the chunk-50 ACT recipe, 1,409 demos) scored 297/500, 3 episodes short. More
# randomized demos raised the continuous ACT in every condition (nominal 280 -> 313/500 when the first 468
# were added), so this run trains the same token recipe, unchanged, on all three datasets: the 941 nominal
# demos, the first 468 randomized ones and act_film_multi300_randomized_1000's 469 randomized DART demos
# (seeds 1500..1999), 1,878 demos with one normalization over all three. The update budget stays 6,500
# updates of batch 64 (about 0.5 s each on this CPU), so training stays within issue 5's 60 minutes; greedy
# tokens, the ensemble m = 0.1, the 500 test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'               (nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]' (first randomized set)
#   vla pipeline experiment=act_film_multi300_randomized_1000 'only=[collect,convert]' (second randomized set)
#   vla pipeline experiment=token_film_multi300_randomized_1000
# Planned in session 42 before it ran.
name: token_film_multi300_randomized_1000
root: data/experiments/token_film_multi300_randomized_1000
stages:
  - train:
      policy: token
      chunk_size: 50
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.film: true
      policy.small_cnn_channels: [16, 32, 64, 64]
      policy.dim_model: 128
      policy.n_heads: 4
      policy.dim_feedforward: 512
      policy.n_encoder_layers: 2
      policy.n_decoder_layers: 1
      policy.token_dim: 32
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/act_film_multi300_randomized_mix/lerobot
        - data/experiments/act_film_multi300_randomized_1000/lerobot
      out: ${root}/token_film
      steps: 6500
      batch_size: 64
      val_episodes: 50
      val_every: 3250
      save_every: 3250
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/token_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.1
