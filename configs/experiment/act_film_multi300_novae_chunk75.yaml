# @package _global_
# Issue 5: act_film_multi300_novae_18k's recipe and data with a longer chunk, k = 75 (2.5 s at 30 Hz) in
# place of 50 (1.67 s). The chunk length has been the largest single lever here: 51, 168 and 280/500
# nominal for k = 10, 30 and 50 (sessions 31, 34, 35; with the CVAE). k = 100 (session 37) scored 209/500,
# but with 6,000 updates against k = 50's 10,000 and the CVAE, so the schedule and the chunk were not
# separated. Without the CVAE an update is cheaper, so a longer chunk now fits a useful schedule within
# the hour. Side by side today (a throwaway timing with scripts/_benchenv's synthetic update, batch 64,
# 2 threads, medians of 3 alternating rounds of 10): k = 50 227 ms, k = 75 255 ms, k = 100 341 ms per
# update. k = 75 is a step past ACT's own chunk in seconds (100 steps at 50 Hz = 2 s, 60 steps here), and
# costs 12% more than k = 50. ACT's paper finds the chunk its largest ablation, best at 2 s.
# Data: novae_18k's two datasets (the 941 nominal and 468 randomized DART demos), where its checkpoint
# average scored the most nominal successes of any ACT here chosen without the test seeds (365/500).
# Updates: 14,000 (about 2.2 epochs of the two datasets; novae_18k's best checkpoints saw 1.39-2.78).
# Rule, set before it runs: if the first 300 updates average more than 0.244 s each (14,000 would pass
# 57 min), the run is stopped and restarted with the steps cut to fit 57 min at that rate, in thousands,
# its checkpoints at quarters; the cut is committed before the restart.
# Cut by that rule: the first 370 updates ran at 0.30 s each (0.33 s from the start; 218-246 samples/s),
# so 14,000 would take about 70 min. That run was stopped and deleted; this one trains 11,000 updates
# (55 min at 0.30 s; 1.71 epochs of 412,178 training frames), checkpoints every 2,750. The candidates
# are then the checkpoints at 8,250 and 11,000 and the average of 5,500, 8,250 and 11,000.
# Selection, set before the run, on 100 validation episodes per condition (seeds 200000.., 20 per task;
# nominal plus randomized; a tie goes to the later candidate): the checkpoints at 10,500 and 14,000
# updates, and the uniform average of the weights at 7,000, 10,500 and 14,000 (what won in novae_18k).
# The candidate with the most successes is the result; the test-seed evals below name the final one, and
# a winner that is not the final one gets its own test-seed evals, added before they run.
# The ensemble keeps m = 0.1 (weights exp(-m i), i = 0 the oldest prediction; at k = 75 the newest of 75
# predictions weighs 0.0006 of the oldest, at k = 50 0.007). Rule, added while it trained, before any
# eval: the selected candidate is also scored on the same validation seeds with m = 0.067, which keeps
# k = 50's m k = 5 (the newest prediction weighs 0.007 of the oldest again); if it scores more, the
# test-seed evals use it (stages added before they run; a tie keeps m = 0.1).
# All else as novae_18k: one process, 2 threads, batch 64, no CVAE, FiLM, MiniLM, the auxiliary target
# loss, the model, seed 0, lr 3e-4 with warmup and cosine.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_novae_chunk75
# Planned in session 48 before it ran.
# Measured (session 48, 2-core AMD EPYC): train 49.1 min (2,949 s; 11,000 updates at a mean of 0.266 s,
# nothing else running), 1.71 epochs of 1,359 training episodes and 412,178 frames; validation L1 0.0266 and
# target error 2.66 cm (over 75-step chunks, so the L1 is not comparable to k = 50's). Greedy, the ensemble.
#   selection, validation seeds 200000.. (100 per condition, 20 per task), nominal + randomized, m = 0.1:
#     update 8,250 36 + 28 = 64; 11,000 27 + 31 = 58; the average of 5,500, 8,250 and 11,000 30 + 37 = 67,
#     the selected candidate. With m = 0.067 the average scores 33 + 40 = 73, so the test eval uses it.
#     novae_18k's average scored 69 + 57 = 126 on these seeds (by seed, nominal: it won 41, lost 2;
#     randomized: 30 won, 10 lost). Knocked over: 56 and 43 of 100, against novae_18k's 26 and 27.
#   test seeds from 100000, 100 per task, paired by seed (McNemar), the average with m = 0.067:
#   nominal: 157/500 (31.4%, CI 27.5-35.6%; cup 21, box 53, bottle 2, move cup 33, move box 48) against
#     novae_18k's average's 365 (by seed 12 won, 220 lost; chi2 184.7); knocked_over 256 (the bottle 90,
#     the cup 68, move cup 57), no_grasp 67, stopped_short 13, dropped 5, timeout 2, wrong_object 0;
#     4.14 ms p50 per call. Its successes took a median of 346 steps (11.5 s), novae_18k's average's 248.
#   randomized (added after the nominal eval, before it ran): 155/500 (31.0%, CI 27.1-35.2%; cup 29, box
#     36, bottle 13, move cup 49, move box 28) against novae_18k's average's 260 (38 won, 143 lost; chi2
#     59.8) and novae_randomized_1000's 268 (43 won, 156 lost); knocked_over 224, no_grasp 108,
#     wrong_object 0; 3.97 ms p50.
# Reading: at k = 75 the policy knocks objects over about twice as often as at k = 50 on the same data,
# and the longer chunk is far worse, not a step toward 80%. The schedule does not explain it: novae
# (session 43: k = 50, the same two datasets, 12,000 updates, 1.86 epochs) scored 348/500. With the
# ensemble, each executed action is the weighted mean of predictions made up to 75 steps (2.5 s) before;
# at m = 0.1 the oldest ones weigh most, and m = 0.067 helped only within noise (+6 of 200). So on this
# hour's schedule the chunk's optimum is near k = 50 (k = 30, 50, 75 and 100 have now scored 168,
# 280-365, 157 and 209 of 500 nominal, across recipes).
name: act_film_multi300_novae_chunk75
root: data/experiments/act_film_multi300_novae_chunk75
stages:
  - train:
      policy: act
      chunk_size: 75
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
      steps: 11000
      batch_size: 64
      val_episodes: 50
      val_every: 2750
      save_every: 2750
      threads: 2
      seed: 0
  # Checkpoint selection on validation seeds (200000.., 20 per task), never on the test seeds.
  - eval:
      checkpoint: ${root}/act_film/checkpoints/008250
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update8250
  - eval:
      checkpoint: ${root}/act_film/checkpoints/008250
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update8250
  - eval:
      checkpoint: ${root}/act_film/checkpoints/011000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update11000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/011000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update11000
  # The uniform average of the three checkpoints' weights (made after training, before its evals):
  #   .venv/bin/python scripts/average_checkpoints.py \
  #     data/experiments/act_film_multi300_novae_chunk75/act_film/checkpoints/{005500,008250,011000} \
  #     --out data/experiments/act_film_multi300_novae_chunk75/averaged
  - eval:
      checkpoint: ${root}/averaged/011000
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
      checkpoint: ${root}/averaged/011000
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
  # The selected candidate (the average: 30 + 37 = 67) with m = 0.067, by the rule in the header.
  - eval:
      checkpoint: ${root}/averaged/011000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.067
      video: false
      out: ${root}/eval/select_nominal_averaged_m0.067
  - eval:
      checkpoint: ${root}/averaged/011000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.067
      video: false
      out: ${root}/eval/select_randomized_averaged_m0.067
  # The test seeds (100000.., 100 per task): the selected candidate, the average with m = 0.067 (33 + 40
  # = 73 on the validation seeds, against 30 + 37 at m = 0.1). At first only the nominal condition: on the
  # same validation seeds the selected candidate scores about half of novae_18k's average (69 + 57 =
  # 126), so this run cannot reach a target novae_18k misses. The randomized eval was added at the end
  # (below); the paraphrase eval was not run.
  - eval:
      checkpoint: ${root}/averaged/011000
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.067
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.067_averaged
  # Added in session 48 after the nominal eval, before it ran, since the session had the time left: the
  # same candidate under the randomized condition.
  - eval:
      checkpoint: ${root}/averaged/011000
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.067
      out: ${root}/eval/randomized_ensemble0.067_averaged
