# @package _global_
# Issue 5: the multi-task ACT with more passes over its data. act_film_multi300_novae, the best ACT
# (348/500 nominal, 242/500 randomized), trained 12,000 updates (1.86 epochs) in 48.8 min (0.243 s per
# update, session 43); each gain of ACT here came with more passes (0.87 epochs: 219/500, 1.55: 313, 1.86:
# 348). This run is novae with one change, 18,000 updates in place of 12,000 (about 2.8 epochs).
# How it was planned (session 44): a first plan (act_film_multi300_novae_ddp, commit 81169fe) ran novae as
# two one-thread DDP processes (the pipeline's new `nproc: 2`) for 20,000 updates, from a quick timing
# that gave DDP 1.66x over one process of 2 threads; that timing left out the denormal flush that
# `vla train` sets. Timed properly (`scripts/bench_ddp_cpu.py`, fresh processes, alternating rounds,
# nothing else running) one update took 176 ms with 2 threads, 275 ms with 1 and 178 ms as two DDP
# processes: no gain. In training, the DDP run took 0.18-0.19 s per update over its first 690 updates
# (about 62 min for 20,000, over the hour), so it was stopped there, before any validation or eval; then
# 510 updates of this recipe in one process of 2 threads took 0.17 s each (this machine is faster than
# session 43's: 176 ms against 213 ms in the same synthetic update). 18,000 updates at 0.17-0.18 s are
# 51-54 min. All else as novae: one process, 2 threads, batch 64, the two datasets (941 nominal + 468
# randomized DART demos), k = 50, no CVAE, the model, seed 0, lr 3e-4 with warmup and cosine, the ensemble
# m = 0.1, the 500 test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'   (the randomized one)
#   vla pipeline experiment=act_film_multi300_novae_18k
# Planned in session 44 before it ran.
# Measured (session 44, 2-core AMD EPYC, nothing else running during training): train 47.8 min (2,870 s,
# 18,000 updates, 0.159 s each, 2.78 epochs) plus 6 s of set-up, within issue 5's 60 minutes; 956,017
# parameters. Validation (the same 50 episodes as novae's): L1 0.0203 (novae 0.0217), target error 2.42 cm
# (2.51). Greedy, the ensemble m=0.1, the 500 test seeds from 100000, 100 per task. novae's per-episode
# results were lost with session 43's machine, so the comparisons with it are unpaired (a two-proportion
# z test on the same seeds):
#   nominal: 309/500 (61.8%, CI 57.5-66.0%; cup 59, box 81, bottle 33, move cup 62, move box 74) against
#     novae's 348/500 (z -2.6, p 0.009): worse; knocked_over 148 (the bottle 67, the cup 29, move cup 33),
#     no_grasp 30, stopped_short 9, dropped 3, timeout 1, wrong_object 0; 2.07 ms p50, 2.67 ms p95 per call
#   randomized: 262/500 (52.4%, CI 48.0-56.7%; cup 45, box 71, bottle 25, move cup 65, move box 56) against
#     242/500 (z 1.3, p 0.21): not separated; knocked_over 174, no_grasp 45, wrong_object 0; 2.13 ms p50
#     (14.7 ms p95: a fresh-clone test run shared the CPU); issue 5 asks 60%: not reached
#   held-out paraphrases: 276/500 (55.2%, CI 50.8-59.5%; cup 57, box 75, bottle 30, move cup 52, move box
#     62) against novae's 321/500 (z -2.9, p 0.004) and this policy's 309/500 on the training wording (by
#     seed 29 won, 62 lost; McNemar chi2 11.3); wrong_object 0; issue 5 asks 50%: met
#   the checkpoint at update 13,500 (three quarters through the cosine schedule), evals added after the
#   three above: nominal 356/500 (71.2%, CI 67.1-75.0%; cup 68, box 96, bottle 51, move cup 74, move box
#   67) against the final 309/500 (by seed 89 won, 42 lost; chi2 16.2) and novae's 348/500 (z 0.55, not
#   separated); knocked_over 95, no_grasp 23, dropped 16, stopped_short 10, wrong_object 0; randomized
#   239/500 (47.8%, CI 43.5-52.2%) against the final 262/500 (46 won, 69 lost; chi2 4.2)
#   the checkpoint at update 9,000 (half way, 1.4 epochs): nominal 368/500 (73.6%, CI 69.6-77.3%; cup 83,
#   box 96, bottle 42, move cup 63, move box 84) against the final 309 (103 won, 44 lost; chi2 22.9), the
#   13,500 checkpoint's 356 (59 won, 47 lost; chi2 1.1) and novae's 348 (z 1.4, p 0.16); knocked_over 107
#   (the bottle 56), no_grasp 10, stopped_short 10, timeout 3, dropped 2, wrong_object 0; 2.04 ms p50;
#   randomized 252/500 (50.4%, CI 46.0-54.8%) against the final 262/500 (62 won, 72 lost; chi2 0.6)
#   selection on the validation seeds (session 45; nominal + randomized of 100 each, 20 per task): update
#     9,000 76 + 47 = 123; 13,500 68 + 53 = 121; 18,000 54 + 51 = 105; the average of the three 69 + 57 = 126.
#     A rule that never looks at the test seeds picks the average.
#   the average on the test seeds (session 46; its three stages added before they ran, the paraphrase one
#   not run for time): nominal 365/500 (73.0%, CI 68.9-76.7%; cup 70, box 96, bottle 46, move cup 61, move
#   box 92), level with update 9,000's 368 (by seed 43 won, 46 lost; chi2 0.0) and above the final 309 (81
#   won, 25 lost; chi2 28.5) and novae_randomized_1000's 337 (85 won, 57 lost; chi2 5.1); knocked_over 109
#   (the bottle 52), stopped_short 12, no_grasp 8, dropped 5, timeout 1, wrong_object 0; randomized 260/500
#   (52.0%, CI 47.6-56.3%) against the final 262 (41 won, 43 lost) and novae_randomized_1000's 268 (65 won,
#   73 lost); knocked_over 167, wrong_object 0. 7.0 and 7.4 ms p50 per call (the CPU shared with a collect
#   and evals; the randomized eval was paused (SIGSTOP) while act_film_multi300_novae_bottle trained).
#   So the best nominal policy chosen without the test seeds scores 365/500, not 400.
# Half again as many passes lowered the validation error; the final checkpoint did worse in the closed
# loop on the nominal scenes and the paraphrases (more knock-overs) and not separably better on the
# randomized ones. The checkpoints at 9,000 and 13,500 did better on the nominal scenes (the 13,500 one
# worse on the randomized ones): the second half of the schedule traded nominal success away. Picked
# among the run's checkpoints on the test seeds, the 368 and 356 are slightly optimistic.
# Session 48, the selected average with other ensemble coefficients on the same validation seeds (100
# per condition): m = 0.05 68 + 57 = 125 (by seed, m = 0.1 won 5 and lost 4 nominal, 6 and 6
# randomized), m = 0.1 69 + 57 = 126, m = 0.2 66 + 52 = 118 (m = 0.1 won 8, lost 5 nominal; 8, 3
# randomized; the bottle 3 of 20 against 9). The coefficient is not what keeps this policy from 80%.
name: act_film_multi300_novae_18k
root: data/experiments/act_film_multi300_novae_18k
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
      steps: 18000
      batch_size: 64
      val_episodes: 50
      val_every: 4500
      save_every: 4500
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
  # Added after the three evals above: the checkpoints at updates 13,500 (about 2.1 epochs, the cosine
  # schedule not yet at its end) and 9,000, to see whether the closed loop was better earlier in this run.
  - eval:
      checkpoint: ${root}/act_film/checkpoints/013500
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/nominal_ensemble0.1_update13500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/013500
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/randomized_ensemble0.1_update13500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/009000
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/nominal_ensemble0.1_update9000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/009000
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/randomized_ensemble0.1_update9000
  # Added in session 45: the checkpoints at 9,000, 13,500 and 18,000 updates and the uniform average of
  # their weights, scored on 100 validation episodes under each condition (seeds 200000.., 20 per task),
  # to see which of them a selection that never looks at the test seeds would have chosen. The average:
  #   .venv/bin/python scripts/average_checkpoints.py \
  #     data/experiments/act_film_multi300_novae_18k/act_film/checkpoints/{009000,013500,018000} \
  #     --out data/experiments/act_film_multi300_novae_18k/averaged
  - eval:
      checkpoint: ${root}/act_film/checkpoints/009000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update9000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/009000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update9000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/013500
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update13500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/013500
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update13500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/018000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update18000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/018000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update18000
  - eval:
      checkpoint: ${root}/averaged/018000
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
      checkpoint: ${root}/averaged/018000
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
  # Added in session 46, before they ran: the candidate the validation seeds picked (the average), on the
  # test seeds, nominal, randomized and the held-out paraphrases.
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/nominal_ensemble0.1_averaged
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/randomized_ensemble0.1_averaged
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/heldout_paraphrases_ensemble0.1_averaged
  # Added in session 48, before they ran: the selected average with the ensemble's m at 0.05 and 0.2 on
  # the same validation seeds (m = 0.1 scored 69 + 57 = 126 there), to see how much the coefficient leaves
  # on the table for the best nominal policy.
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.05
      video: false
      out: ${root}/eval/select_nominal_averaged_m0.05
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.05
      video: false
      out: ${root}/eval/select_randomized_averaged_m0.05
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.2
      video: false
      out: ${root}/eval/select_nominal_averaged_m0.2
  - eval:
      checkpoint: ${root}/averaged/018000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.2
      video: false
      out: ${root}/eval/select_randomized_averaged_m0.2
