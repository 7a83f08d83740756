# @package _global_
# Issue 5: more randomized scenes. act_film_multi300_randomized_mix's 468 demos from randomized scenes, beside
# the 941 nominal ones, raised every condition: nominal 280 -> 313/500, randomized 144 -> 232/500, held-out
# paraphrases 245 -> 306/500. Issue 5 asks 80% nominal and 60% randomized. This run doubles the randomized
# demos: 500 more DART demos under `condition=randomized` on seeds 1500..1999 (disjoint from 0..1499 and the
# test seeds from 100000), trained on beside both earlier sets (`dataset=[...]`, one normalization over all
# three). All else as randomized_mix: k = 50, seed 0, batch 64, the ensemble m = 0.1, the same three evals on
# the 500 test seeds. The plan gave 10,000 updates (about 1.15 epochs of the larger set); session 42 started
# them, and on the three datasets an update took 0.42 s (0.32 s for randomized_mix on two), about 70 minutes
# in all, so it stopped that run at update 720, before any validation or eval, and planned 7,500 updates
# (about 53 minutes) to stay within issue 5's 60 minutes.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'               (nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]' (first randomized set)
#   vla pipeline experiment=act_film_multi300_randomized_1000
# Planned in session 41 before it ran; session 41 ran its collect and convert stages only.
# Measured (session 41, collect and convert only; the collect shared the CPU with short benchmarks): the
# expert kept 469 of 500 under the randomized condition and the DART noise (cup 99, box 97, bottle 77, move
# cup 99, move box 97); collect 794 s, convert 914 s (142,206 frames).
# Measured (session 42, train and two evals): train 48.5 min (2,901 s and 10 s of set-up; 7,500 updates at
# 0.39 s each, 1,828 training episodes, 554,848 frames, 0.87 epochs against randomized_mix's 1.55; nothing
# else ran), validation L1 0.0247, target error 3.33 cm (randomized_mix: 0.0215 and 2.76 cm at 7,500, on
# other validation episodes). The ensemble m=0.1 on the 500 test seeds from 100000:
#   nominal: 219/500 (43.8%, CI 39.5-48.2%; cup 60, box 50, bottle 26, move cup 41, move box 42) against
#     randomized_mix's 313/500 (by seed it won 43, lost 137; McNemar chi2 48.0): worse; knocked_over 168,
#     no_grasp 86; 3.82 ms p50 per call
#   randomized: 133/500 (26.6%, CI 22.9-30.6%) against 232/500 (won 36, lost 135; chi2 56.2), wrong_object
#     7/500 (this eval shared the CPU with a test run, so its 4.24 ms p50 and 16.1 ms p95 are not clean)
#   heldout paraphrases: not run (stopped for the session's time)
# More data at fewer passes over it made this ACT worse under both conditions; the token recipe on the same
# three datasets gained (token_film_multi300_randomized_1000).
name: act_film_multi300_randomized_1000
root: data/experiments/act_film_multi300_randomized_1000
stages:
  - collect:
      task: all
      condition: randomized
      episodes: 500
      seed: 1500
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_r
  - convert:
      raw:
        - ${root}/episodes_r
      out: ${root}/lerobot
      repo_id: local/act_film_multi300_randomized_1000
      seed: 0
  - train:
      policy: act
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
      policy.n_vae_encoder_layers: 2
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/act_film_multi300_randomized_mix/lerobot
        - ${root}/lerobot
      out: ${root}/act_film
      steps: 7500
      batch_size: 64
      val_episodes: 50
      val_every: 2500
      save_every: 2500
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/act_film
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
  - eval:
      checkpoint: ${root}/act_film
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1
  - eval:
      checkpoint: ${root}/act_film
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1
