# @package _global_
# Issue 5: the chunk length of the multi-task ACT. Every policy here has predicted chunks of k = 10 actions
# (0.33 s at 30 Hz), where ACT (Zhao et al. 2023) predicts k = 100 (2 s at 50 Hz) and finds the chunk length
# the largest of its ablations (1% success at k = 1 against 44% at k = 100 on its transfer task): a long
# chunk, averaged by the temporal ensemble, commits the policy to a smooth path and cuts the compounding of
# per-step errors. This run is act_film_multi300 (51/500 with the ensemble m = 0.1) with one change,
# chunk_size 30 (1.0 s), on the same dataset, seed, schedule and evals. The ensemble keeps m = 0.1
# (weights exp(-0.1 i), i = 0 the oldest prediction covering the step), so up to 30 predictions are
# averaged in place of 10, the newest weighing exp(-2.9) = 0.055 of the oldest.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'   (the shared dataset)
#   vla pipeline experiment=act_film_multi300_chunk30
# Planned in session 33 before it ran with 14,000 updates (act_film_multi300 ran them in 51.9 min at 4.5
# updates/s); the 30 decoder queries add little to a CNN-bound update. If the rate after the frame cache
# is below 4.0 updates/s, the run is stopped and steps cut to fit 58 minutes before it runs again.
# Session 34: the first start ran at 3.06 updates/s (updates 650-1240 after the frame cache; batch 64 on
# 2 threads), so it was stopped at update 1240 (7 min) and cut to 10,000 updates (54.5 min at that rate,
# plus about 1.5 min of start-up), validation and checkpoints every 2,500; all else as planned.
# Eval: the temporal ensemble (m = 0.1) on the first 150 test episodes (act_film_multi300: 12/150 there),
# then the other 350 if the session has the time.
# Measured (session 34, 2-core AMD EPYC, nothing else running): train 66.1 min (3,965 s, 10,000 updates,
# 2.5 updates/s, 162 samples/s, slowing from 3.1 to 2.1 updates/s over the run), over issue 5's 60 minutes;
# act_film_multi300 ran at 4.5 updates/s in session 31 on another machine, and chunk 10 against chunk 30
# was not timed side by side. Validation L1 0.0170 (normalized actions, over 30 steps in place of 10), target
# error 2.27 cm (act_film_multi300: 2.13), KL 3e-6. Temporal ensemble m=0.1, nominal, wrong_object 0, fell 0,
# 5.3 ms p50 per call (6.3 p95; act_film_multi300: 3.4), 398 calls per episode:
#   the first 150: 49/150 (32.7%, CI 25.7-40.5%; cup 11, box 9, bottle 12, move cup 11, move box 6) against
#     act_film_multi300's 12/150
#     vla eval checkpoint=data/experiments/act_film_multi300_chunk30/act_film task=all condition=nominal
#       episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble executor.m=0.1 video=true
#       video_episodes=1 out=data/experiments/act_film_multi300_chunk30/eval/nominal_ensemble0.1_150
#   the other 350: 119/350 (34.0%, CI 29.2-39.1%)
#   all 500: 168/500 (33.6%, CI 29.6-37.9%; cup 44, box 33, bottle 29, move cup 43, move box 19) against
#     act_film_multi300's 51/500 (10.2%, CI 7.8-13.2%; two-proportion z = 9.0) and the tiny policy's 59/500;
#     knocked_over 181, no_grasp 126 (act_film_multi300: 205, 212), dropped 18, stopped_short 7;
#     touched 470, grasped 192 (421, 77)
# The chunk length is the largest change any run here has made: 3.3x the successes, and the first
# successes on the two move tasks (0 before). Still far from issue 5's 80%, and its training ran 6 minutes
# past the issue's hour on this machine.
name: act_film_multi300_chunk30
root: data/experiments/act_film_multi300_chunk30
stages:
  - train:
      policy: act
      chunk_size: 30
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
