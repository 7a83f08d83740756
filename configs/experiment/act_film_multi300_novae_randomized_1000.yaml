# @package _global_
# Issue 5: the no-CVAE multi-task ACT on all three DART datasets, with its checkpoint chosen on validation
# seeds. act_film_multi300_novae (two datasets: 941 nominal + 468 randomized demos, 12,000 updates, 1.86
# epochs) scored 348/500 nominal and 242/500 randomized; 18,000 updates on the same data
# (act_film_multi300_novae_18k) lowered the validation error but not the closed-loop success (309 and 262 at
# the end, 368 and 252 at update 9,000, picked on the test seeds). Randomized demos were the largest gain on
# the randomized scenes (act_film_multi300_chunk50 against act_film_multi300_randomized_mix: 144 to 232 of
# 500) and helped the nominal ones too (280 to 313); the continuous ACT with the CVAE did not gain from a
# third dataset (act_film_multi300_randomized_1000), but there 7,500 updates gave only 0.87 epochs. This run
# is novae with the third dataset (469 more randomized DART demos, seeds 1500..1999: 1,878 demos, about
# 555,000 frames) and 16,000 updates, the same 1.85 epochs as novae. Its checkpoints at 8,000, 12,000 and
# 16,000 updates are scored on 100 validation episodes under each condition (seeds 200000.., 20 per task);
# rule, set before the run: the checkpoint with the most validation successes, nominal and randomized
# together (the later one on a tie), is the run's result, and it gets the 500 test-seed evals too if it is
# not the final one. Plan rule for time: if the first few hundred updates run slower than 0.21 s each, the
# steps are cut so that training stays within 60 minutes. All else as novae: one process, 2 threads, batch
# 64, k = 50, the model, seed 0, lr 3e-4 with warmup and cosine, the ensemble m = 0.1.
# Amended while it trained, before any eval: a fourth candidate for the selection, the uniform average of
# the three checkpoints' weights (checkpoint averaging, as fairseq and LAWA; written by
# `scripts/average_checkpoints.py` after training, the command below, and scored by the last two stages).
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_randomized_1000 'only=[collect,convert]'    (randomized, 1500..)
#   vla pipeline experiment=act_film_multi300_novae_randomized_1000
#   (after its train stage) .venv/bin/python scripts/average_checkpoints.py \
#     data/experiments/act_film_multi300_novae_randomized_1000/act_film/checkpoints/{008000,012000,016000} \
#     --out data/experiments/act_film_multi300_novae_randomized_1000/averaged
# Planned in session 45 before it ran.
# Measured (session 45, 2-core AMD EPYC, nothing else running during training): the third dataset rebuilt
# by its command (469 of 500 kept, 142,206 frames, as session 42's); train 47.0 min (2,819 s, 16,000 updates,
# 0.176 s each, 1.85 epochs of 1,828 training episodes and 554,848 frames) plus 37 s of set-up, within issue
# 5's 60 minutes; 956,017 parameters; validation (50 episodes of the three datasets, so not comparable with
# novae's) L1 0.0219, target error 2.81 cm. Greedy, the ensemble m=0.1.
#   selection, validation seeds 200000.. (100 per condition, 20 per task), nominal + randomized: update 8,000
#     31 + 31 = 62; 12,000 45 + 43 = 88; 16,000 63 + 54 = 117; the average of the three 50 + 47 = 97. By the
#     rule the final checkpoint (16,000) is the run's result.
#   test seeds from 100000, 100 per task; paired against novae_18k on the same seeds (McNemar), unpaired
#   against novae (z, its per-episode lines lost):
#   nominal: 337/500 (67.4%, CI 63.2-71.4%; cup 83, box 81, bottle 34, move cup 75, move box 64); against
#     novae's 348/500 z -0.75, not separated; against novae_18k's final 309 (97 won, 69 lost; chi2 4.4) and
#     its update-9,000 checkpoint's 368 (57 won, 88 lost; chi2 6.2); knocked_over 110 (the bottle 63),
#     no_grasp 25, stopped_short 17, dropped 11, wrong_object 0; 2.83 ms p50, 4.40 ms p95 per call;
#     issue 5 asks 80%: not reached
#   randomized: 268/500 (53.6%, CI 49.2-57.9%; cup 50, box 81, bottle 29, move cup 56, move box 52), the
#     most of any policy here; against novae's 242/500 z 1.6 (p 0.10); against novae_18k's final 262 (68 won,
#     62 lost; chi2 0.2): not separated; knocked_over 162 (the bottle 68, the cup 43), no_grasp 39,
#     stopped_short 18, dropped 10, timeout 3, wrong_object 0; 2.81 ms p50; issue 5 asks 60%: not reached
#   held-out paraphrases: 346/500 (69.2%, CI 65.0-73.1%; cup 88, box 81, bottle 43, move cup 80, move box
#     54), the most of any policy here; against its own 337 on the training wording (48 won, 39 lost; chi2
#     0.7), novae_18k's 276 (125 won, 55 lost; chi2 26.4) and novae's 321 (z 1.7); wrong_object 0; met
# The third dataset, at novae's passes, moved randomized and paraphrase success up within noise and kept
# nominal success where novae had it; the knock-overs (the bottle above all) are still most failures.
name: act_film_multi300_novae_randomized_1000
root: data/experiments/act_film_multi300_novae_randomized_1000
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
        - data/experiments/act_film_multi300_randomized_1000/lerobot
      out: ${root}/act_film
      steps: 16000
      batch_size: 64
      val_episodes: 50
      val_every: 4000
      save_every: 4000
      threads: 2
      seed: 0
  # Checkpoint selection on validation seeds (200000.., 20 per task), never on the test seeds.
  - eval:
      checkpoint: ${root}/act_film/checkpoints/008000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update8000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/008000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update8000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/012000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update12000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/012000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update12000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/016000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update16000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/016000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update16000
  # The test seeds (100000.., 100 per task): the final checkpoint.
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
  # The averaged candidate on the validation seeds (the amendment above).
  - eval:
      checkpoint: ${root}/averaged/016000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_averaged
  - eval:
      checkpoint: ${root}/averaged/016000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_averaged
