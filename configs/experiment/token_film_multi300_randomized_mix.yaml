# @package _global_
# Issue 5: the token policy by behavior cloning at 60% nominal. The best token policy so far, tiny tokens
# (tiny_film_multi300_2core), scores 59/500; the best ACT, act_film_multi300_randomized_mix, 313/500. This
# run is that ACT's recipe with the token head in place of the continuous one (`policy=token`: ACT's
# encoders, FiLM, MiniLM instruction, auxiliary target loss and transformer, 256 bins per DOF, no CVAE),
# on the same 1,409 demos (941 nominal, 468 randomized) and the same chunk k = 50, seed 0 and batch 64.
# Its head is the factorized one (`policy.token_dim=32`, new in session 41): at k = 50 the dense head's
# 128 -> 31 x 256 Linear and its cross-entropy took an update from 0.34 s (ACT) to 0.76 s on this CPU,
# which would leave 4,500 updates in 60 minutes; factorized, an update takes about 0.49 s, so 6,500 fit.
# Greedy (argmax) tokens, the temporal ensemble m = 0.1, the 500 test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'               (nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]' (randomized dataset)
#   vla pipeline experiment=token_film_multi300_randomized_mix
# Planned in session 41 before it ran.
# Measured (session 41, 2-core AMD EPYC, nothing else running): train 56.4 min in all (the stage's 3,382 s;
# 6,500 updates at 0.51 s each, 1,359 training episodes, 412,178 frames, 1.09M parameters); validation CE
# 1.070, argmax-bin L1 0.0278 (the ACT's L1 0.0221 at 10,000 updates), target error 3.25 cm. Greedy tokens,
# the ensemble m=0.1, the 500 test seeds from 100000, 100 per task; 5.48 ms p50 and 8.31 ms p95 per call,
# 364 calls per episode:
#   nominal: 297/500 (59.4%, CI 55.0-63.6%; cup 80, box 73, bottle 15, move cup 81, move box 48) against the
#     best token policy before, tiny tokens' 59/500, and the continuous ACT's 313/500 on the same demos (it
#     won 66 seeds, lost 82; McNemar chi2 1.5, not separated); knocked_over 130 (the bottle 81), no_grasp 50,
#     stopped_short 20, dropped 3, wrong_object 0; issue 5 asks 60% (300/500): 3 episodes short
name: token_film_multi300_randomized_mix
root: data/experiments/token_film_multi300_randomized_mix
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
