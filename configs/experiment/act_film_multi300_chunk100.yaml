# @package _global_
# Issue 5: the chunk length of the multi-task ACT, past 50. On the same dataset, seed and evals, the chunk
# length has made the largest changes of any run here: k = 10 51/500 nominal, k = 30 168/500, k = 50
# 280/500 (act_film_multi300_chunk50). ACT's own ablation goes on to k = 100 (3.3 s here at 30 Hz). This
# run is act_film_multi300_chunk50 with chunk_size 100, on the same dataset, seed, batch (64) and evals
# (the temporal ensemble m = 0.1, the first 150 test episodes, then the other 350), with fewer updates so
# that it trains within issue 5's 60 minutes:
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'   (the shared dataset)
#   vla pipeline experiment=act_film_multi300_chunk100
# Planned in session 37 before it ran. Session 36 timed 400 updates of each chunk length side by side on
# this machine (2-core AMD EPYC, nothing else running; updates/s over updates 100-400): k = 50 2.50 and
# 2.87, k = 100 1.62, so a k = 100 update costs about 1.65x a k = 50 one. At the k = 50 run's 3.3
# updates/s over 10,000 updates, k = 100 would run at about 2.0/s: 6,000 updates in about 50 min (at
# session 36's standing k = 50 rate of 3.1/s, 53 min). Fewer updates cost the k = 50 run some fit: its
# validation L1 was 0.0227 at 5,000 updates, 0.0197 at 7,500 and 0.0189 at 10,000 (target error 2.41,
# 2.38, 2.26 cm); the checkpoints every 1,500 updates say where this one stands. If the training runs
# past 60 minutes, that is reported.
# Measured (session 37, 2-core AMD EPYC): train 61.2 min (3,672 s, 6,000 updates, 8 s of set-up, nothing
# else running), past issue 5's hour by 1.2 min: the rate fell over the run, 1.75, 1.67, 1.62 and 1.54
# updates/s over the four blocks of 1,500 (1.64 overall), against the 2.0 planned. 891 train / 50
# validation episodes. Validation L1 (over 100 steps) 0.0369, 0.0319, 0.0284, 0.0271 at 1,500, 3,000, 4,500,
# 6,000 updates; target error 3.04, 2.59, 2.49, 2.45 cm (chunk 50: 2.26 at 10,000, 2.41 at 5,000). Temporal
# ensemble m=0.1, nominal, wrong_object 0, fell 0, 385 calls per episode:
#   the first 150: 65/150 (43.3%, CI 35.7-51.3%; cup 12, box 18, bottle 6, move cup 9, move box 20) against
#     chunk 50's 78/150 (by seed: 18 won, 31 lost); 4.7 ms p50 per call
#   the other 350: 144/350 (41.1%, CI 36.1-46.4%), 9.9 ms p50 (the CPU shared with a test run and make demo)
#   all 500: 209/500 (41.8%, CI 37.6-46.2%; cup 41, box 62, bottle 15, move cup 38, move box 53) against
#     chunk 50's 280/500: 14.2 points below (two-proportion z = 4.5). knocked_over 209 (chunk 50: 118),
#     no_grasp 53 (76), stopped_short 14, dropped 13, timeout 2; touched 495, grasped 253 (308).
# So chunks of 100 trained for the hour do worse than chunks of 50: the chunk length stops paying between
# 50 and 100 on this budget. One seed, and 6,000 updates against 10,000, so the chunk and the shorter
# schedule are not separated here.
name: act_film_multi300_chunk100
root: data/experiments/act_film_multi300_chunk100
stages:
  - train:
      policy: act
      chunk_size: 100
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
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/act_film
      steps: 6000
      batch_size: 64
      val_episodes: 50
      val_every: 1500
      save_every: 1500
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.1_150
  - eval:
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 350
      seed: 100150
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_350
