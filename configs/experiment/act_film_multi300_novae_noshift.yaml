# @package _global_
# Issue 5: act_film_multi300_novae_18k's recipe and data with one change, no random shift in the image
# augmentation (augment.shift 0 in place of the default 4 pixels; the colour jitter and the paraphrase
# replacement stay). Every ACT here trained with the shift, a DrQ-style pad and random crop, and it was never
# ablated. Its cost is precision: at 64 px and a 60 degree head camera a 4 px shift moves the scene by up
# to 3.75 degrees, about 4 cm at the table, while most failures of the best policy are knock-overs (109 of
# 135 for novae_18k's average on the nominal test seeds, the bottle 52) and its validation target error is
# 2.4 cm. The shift pays where a model sees its data many times; these runs see it under 3 times (2.8
# epochs). The nominal camera never moves. The randomized one turns by up to 3 degrees and moves by up to
# 8 mm, and a third of the training demos (the randomized dataset) already hold such cameras, so the
# randomized condition may lose what the nominal one gains: both are measured.
# Updates: planned as 18,000, as novae_18k, checkpoints at quarters. Rule, set before it runs: if the first 300 updates
# average more than 0.19 s each (18,000 would pass 57 min), the run is stopped and restarted with the
# steps cut to fit 57 min at that rate, in thousands divisible by 4, checkpoints at quarters; the cut is
# committed before the restart.
# Cut by that rule: updates 10-310 ran at 0.218 s each, and updates 10-1,610 at 0.236 s (between 0.17 and
# 0.32 s per 200; the machine is slower today than session 44's 0.159 s). At the rule's 0.218 s, 15,000
# would fit 57 min, but at the 0.236 s measured over 1,600 updates it would take 59 min, so the cut is
# to 14,000 (55 min at 0.236 s; about 2.2 epochs), checkpoints every 3,500. That run was stopped at
# update 1,610 and deleted. The candidates are then the checkpoints at 10,500 and 14,000 and the average
# of 7,000, 10,500 and 14,000.
# Selection, set before the run, as novae_18k's and chunk75's: 100 validation episodes per condition
# (seeds 200000.., 20 per task; nominal plus randomized; a tie goes to the later candidate) for the
# checkpoints at three quarters and at the end, and the uniform average of the weights at a half, three
# quarters and the end. The candidate with the most successes gets the test-seed evals (500 seeds from
# 100000, 100 per task, nominal then randomized), added before they run. The ensemble m = 0.1.
# All else as novae_18k: one process, 2 threads, batch 64, k = 50, no CVAE, FiLM, MiniLM, the auxiliary
# target loss, the model, seed 0, lr 3e-4 with warmup and cosine.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_novae_noshift
# Planned in session 49 before it ran.
# Measured (session 49, 2-core AMD EPYC): train 52.4 min (3,144 s plus 14 s of set-up; 14,000 updates at a
# mean of 0.225 s, nothing else running but one 19 s test), about 2.2 epochs of 1,359 training episodes;
# validation L1 0.0316, 0.0223, 0.0207 and 0.0224 at updates 3,500, 7,000, 10,500 and 14,000 (target error
# 3.13, 2.90, 2.79, 2.77 cm): it rose over the last quarter, which novae_18k's (with the shift) never did.
# Greedy, the ensemble m = 0.1.
#   selection, validation seeds 200000.. (100 per condition, 20 per task), nominal + randomized: update
#     10,500 52 + 39 = 91; update 14,000 53 + 46 = 99 (selected); the average of 7,000, 10,500 and 14,000
#     43 + 36 = 79. novae_18k's average scored 69 + 57 = 126 on the same seeds (by seed it won 28 and lost
#     12 nominal, won 22 and lost 11 randomized).
#   test seeds, update 14,000: nominal 294/500 (58.8%, CI 54.4-63.0%; cup 74, box 85, bottle 38, move cup
#     62, move box 35) against novae_18k's average's 365 (by seed novae_18k won 124, lost 53; McNemar chi2
#     27.7); knocked_over 123 (the bottle 57), no_grasp 44, dropped 32, stopped_short 6, timeout 1,
#     wrong_object 0; 3.6 ms p50 per call; a median of 239 steps where it succeeds (novae_18k's average 248)
#   randomized 232/500 (46.4%, CI 42.1-50.8%; cup 39, box 75, bottle 34, move cup 49, move box 35) against
#     novae_18k's average's 260 (101 won, 73 lost; chi2 4.2) and novae_randomized_1000's 268 (106 won, 70
#     lost; chi2 7.0); knocked_over 145, no_grasp 75, dropped 38, stopped_short 10, wrong_object 0; 3.8 ms p50
# Without the shift the policy knocks objects over about as often (123 against 109 nominal) and grasps
# worse: no_grasp 44 against 8 and dropped 32 against 5; moving the box fell from 92 to 35. The shift is
# worth keeping at this data size and schedule; it is not what stands between the best policy and 80%.
name: act_film_multi300_novae_noshift
root: data/experiments/act_film_multi300_novae_noshift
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
      augment.shift: 0
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/act_film_multi300_randomized_mix/lerobot
      out: ${root}/act_film
      steps: 14000
      batch_size: 64
      val_episodes: 50
      val_every: 3500
      save_every: 3500
      threads: 2
      seed: 0
  # Checkpoint selection on validation seeds (200000.., 20 per task), never on the test seeds.
  - eval:
      checkpoint: ${root}/act_film/checkpoints/010500
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update10500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/010500
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update10500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/014000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update14000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/014000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update14000
  # The uniform average of the three checkpoints' weights (made after training, before its evals):
  #   .venv/bin/python scripts/average_checkpoints.py \
  #     data/experiments/act_film_multi300_novae_noshift/act_film/checkpoints/{007000,010500,014000} \
  #     --out data/experiments/act_film_multi300_novae_noshift/averaged
  - eval:
      checkpoint: ${root}/averaged/014000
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
      checkpoint: ${root}/averaged/014000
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
  # The selected candidate, the checkpoint at 14,000 updates (53 + 46 = 99 on the validation seeds), on the
  # test seeds: stages added after selection, before they ran.
  - eval:
      checkpoint: ${root}/act_film/checkpoints/014000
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
      out: ${root}/eval/nominal_ensemble0.1_update14000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/014000
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/randomized_ensemble0.1_update14000
