# @package _global_
# Issue 5: ACT without its CVAE, to get more updates into the hour. act_film_multi300_randomized_mix, the
# best multi-task ACT (313/500 nominal, 232/500 randomized), trained 10,000 updates (1.55 epochs of its
# 1,409 demos) in 56.4 min; on three datasets with 7,500 updates (0.87 epochs) the same recipe fell to
# 219/500, so within the hour this ACT is short of passes over its data. Timed side by side in session 43
# (one update, batch 64, 2 threads, synthetic batch, alternating rounds): 357 ms with the CVAE encoder
# (2 layers over [CLS, state, 50 actions]), 224 ms without it (`policy.use_vae=false`: z = 0 in training
# as at inference, no KL term), 1.59x faster. The ACT paper finds the CVAE matters for human
# demonstrations and little for scripted ones; these come from a deterministic analytic expert (with DART
# noise). This run is randomized_mix with that one change and the updates it buys: 12,000 in place of
# 10,000 (1.9 epochs). The plan first gave 14,000 (about 0.21 s each from randomized_mix's 0.338 s x
# 224/357, about 50 min); in training they took 0.27 s (updates 760 to 1,320), about 63 min in all, over
# the hour, so that run was stopped at update 1,320, before any validation or eval, and this one trains
# 12,000 (about 54 min). All else as randomized_mix: the same two datasets (941 nominal + 468 randomized DART demos),
# k = 50, the same model, seed 0, batch 64, lr 3e-4 with warmup and cosine, the ensemble m = 0.1, the 500
# test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'              (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'   (the randomized one)
#   vla pipeline experiment=act_film_multi300_novae
# Planned in session 43 before it ran.
# Measured (session 43, 2-core AMD EPYC, nothing else running during training): train 48.8 min (2,925 s,
# 12,000 updates, 0.243 s each against randomized_mix's 0.338 s, 1.86 epochs) plus 11 s of set-up, within
# issue 5's 60 minutes; 956,017 parameters (1,369,137 with the CVAE). Validation (the same 50 episodes as
# randomized_mix's, same seed and datasets): L1 0.0217 (0.0221), target error 2.51 cm (2.68). The CVAE of
# randomized_mix had collapsed anyway: its validation KL was 7e-5 at update 2,500 and 3e-6 at 10,000, so z
# carried next to nothing. Greedy, the ensemble m=0.1, the 500 test seeds from 100000, 100 per task:
#   nominal: 348/500 (69.6%, CI 65.4-73.5%; cup 80, box 73, bottle 47, move cup 80, move box 68) against
#     randomized_mix's 313/500 (by seed 87 won, 52 lost; McNemar chi2 8.3); knocked_over 99 (the bottle
#     52), no_grasp 31, stopped_short 16, dropped 5, timeout 1, wrong_object 0; grasped 358 (351); 4.24 ms
#     p50, 6.04 ms p95 per call; issue 5 asks 80% (400/500): not reached
#   randomized: 242/500 (48.4%, CI 44.0-52.8%; cup 36, box 65, bottle 28, move cup 68, move box 45)
#     against 232/500 (81 won, 71 lost; chi2 0.5); knocked_over 147, no_grasp 85, wrong_object 0; 3.72 ms
#     p50; issue 5 asks 60%: not reached
#   held-out paraphrases: 321/500 (64.2%, CI 59.9-68.3%; cup 75, box 68, bottle 44, move cup 76, move box
#     58) against randomized_mix's 306/500 (81 won, 66 lost; chi2 1.3) and this policy's 348/500 on the
#     training wording (28 won, 55 lost; chi2 8.1); wrong_object 0; issue 5 asks 50%: met. (This eval
#     shared the CPU with a fresh-clone `make test` for 10 of its 21 minutes: 16.5 ms p95; success does
#     not depend on timing.)
name: act_film_multi300_novae
root: data/experiments/act_film_multi300_novae
stages:
  - train:
      policy: act
      chunk_size: 50
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.film: true
      policy.use_vae: false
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
      out: ${root}/act_film
      steps: 12000
      batch_size: 64
      val_episodes: 50
      val_every: 3000
      save_every: 3000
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
