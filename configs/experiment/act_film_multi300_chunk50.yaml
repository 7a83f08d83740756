# @package _global_
# Issue 5: the chunk length of the multi-task ACT, past 30. act_film_multi300_chunk30 (k = 30, 1.0 s at
# 30 Hz) scored 168/500 nominal against act_film_multi300's 51/500 with k = 10: the largest change any run
# here has made, as ACT's ablation (k = 1 to 100) predicts. This run is act_film_multi300_chunk30 with one
# change, chunk_size 50 (1.67 s), on the same dataset, seed, schedule (10,000 updates of batch 64) and
# evals (the temporal ensemble m = 0.1, the first 150 test episodes, then the other 350).
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'   (the shared dataset)
#   vla pipeline experiment=act_film_multi300_chunk50
# Planned in session 35 before it ran, after timing 400 updates of each chunk length side by side on this
# machine (2-core AMD EPYC, nothing else running; updates/s over updates 100-400, the frame cache built):
# k = 10: 4.75 and 4.93, k = 30: 3.30, k = 50: 2.74; with the CPU dropout of this session's
# vla/policies/transformer.py (torch's bernoulli_ mask took 25% of a k = 50 update): k = 50: 3.51. 10,000
# updates at 3.51/s take 47.5 min; session 34's rate fell by a fifth over its run, which would make it 59.
# If the training runs past 60 minutes, that is reported; the checkpoints every 2,500 updates say where
# it stood.
# Measured (session 35, 2-core AMD EPYC, nothing else running): train 50.4 min (3,025 s, 10,000 updates,
# 3.3 updates/s throughout, 212 samples/s) plus 7 s of set-up, within issue 5's 60 minutes. Validation L1
# 0.0189 (normalized actions, over 50 steps), target error 2.26 cm (chunk 30: 2.27), KL 3e-6. Temporal
# ensemble m=0.1, nominal, wrong_object 0, fell 0, 3.4 and 3.1 ms p50 per call (the two runs; 4.8 and 4.0
# p95), 357-371 calls per episode:
#   the first 150: 78/150 (52.0%, CI 44.1-59.8%; cup 17, box 19, bottle 13, move cup 15, move box 14)
#     against chunk 30's 49/150
#   the other 350: 202/350 (57.7%, CI 52.5-62.8%)
#   all 500: 280/500 (56.0%, CI 51.6-60.3%; cup 62, box 75, bottle 42, move cup 62, move box 39) against
#     act_film_multi300_chunk30's 168/500 (33.6%, CI 29.6-37.9%; two-proportion z = 7.1) and
#     act_film_multi300's 51/500; knocked_over 118, no_grasp 76 (chunk 30: 181, 126), dropped 20,
#     stopped_short 6; touched 495, grasped 308 (chunk 30: 470, 192)
# Added after the plan, run after the nominal evals, the first 150 seeds, the ensemble m=0.1:
#   held-out paraphrases (instructions=heldout): 70/150 (46.7%, CI 38.9-54.6%; cup 17, box 19, bottle 12,
#     move cup 12, move box 10), wrong_object 0, against 78/150 on the training wording; issue 5 asks 50%
#   randomized: 42/150 (28.0%, CI 21.4-35.7%; cup 13, box 6, bottle 4, move cup 10, move box 9); knocked_over
#     55, no_grasp 48; issue 5 asks 60% (part of this eval shared the CPU with a test run)
#   nominal with the ensemble m = 0.01 (ACT's value; newest of 50 weighs exp(-0.49) = 0.61 of the oldest):
#     72/150 (48.0%, CI 40.2-55.9%) against 78/150 with m = 0.1, within the CI
# Planned in session 39 before they ran, to give the held-out paraphrases and randomized conditions issue 5's
# 100 episodes per task: the same two evals on the other 350 test seeds (100150..100499).
# Measured (session 39, nothing else running):
#   held-out paraphrases, the other 350: 175/350 (50.0%, CI 44.8-55.2%), 3.77 ms p50; all 500: 245/500 (49.0%,
#     CI 44.6-53.4%; cup 57, box 63, bottle 43, move cup 52, move box 30), wrong_object 0, against 280/500 on
#     the training wording (by seed 31 won, 66 lost; McNemar chi2 11.9); issue 5 asks 50%: 5 episodes short
#   randomized, the other 350: 102/350 (29.1%, CI 24.6-34.1%), 3.48 ms p50; all 500: 144/500 (28.8%, CI
#     25.0-32.9%; cup 29, box 32, bottle 11, move cup 42, move box 30), knocked_over 180, no_grasp 151,
#     wrong_object 4 (0.8%); issue 5 asks 60%
name: act_film_multi300_chunk50
root: data/experiments/act_film_multi300_chunk50
stages:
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
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/act_film
      steps: 10000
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
  - eval:  # added after the plan, run after the nominal evals
      checkpoint: ${root}/act_film
      task: all
      instructions: heldout
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1_150
  - eval:  # added after the plan, run after the nominal evals
      checkpoint: ${root}/act_film
      task: all
      condition: randomized
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1_150
  - eval:  # added after the plan: the ensemble coefficient for the long chunk (issue 5's m ablation)
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.01
      out: ${root}/eval/nominal_ensemble0.01_150
  - eval:  # session 39: the other 350 test seeds, held-out paraphrases
      checkpoint: ${root}/act_film
      task: all
      instructions: heldout
      episodes: 350
      seed: 100150
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1_350
  - eval:  # session 39: the other 350 test seeds, randomized
      checkpoint: ${root}/act_film
      task: all
      condition: randomized
      episodes: 350
      seed: 100150
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1_350
