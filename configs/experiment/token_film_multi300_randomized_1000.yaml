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
# Measured (session 42, 2-core AMD EPYC, nothing else running): train 44.5 min in all (the stage's 2,668 s;
# 6,500 updates at 0.41 s each, 1,828 training episodes, 554,848 frames, 1.09M parameters); validation CE
# 1.096, argmax-bin L1 0.0307, target error 3.51 cm (50 validation episodes of the larger set, so not the
# same episodes as randomized_mix's). Greedy tokens, the ensemble m=0.1, the 500 test seeds from 100000, 100
# per task; 5.20 ms p50 and 7.35 ms p95 per call, 367 calls per episode:
#   nominal: 308/500 (61.6%, CI 57.3-65.8%; cup 73, box 77, bottle 17, move cup 84, move box 57) against
#     297/500 on two datasets (by seed it won 63, lost 52; McNemar chi2 0.9, not separated) and the
#     continuous ACT's 313/500 on two datasets (won 75, lost 80; chi2 0.1); knocked_over 112 (the bottle 73),
#     no_grasp 44, stopped_short 32, dropped 4, wrong_object 0; issue 5's 60% (300/500) is reached on the
#     point estimate, with the CI's lower end at 57.3%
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
