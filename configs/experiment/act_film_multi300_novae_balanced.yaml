# @package _global_
# Issue 5: act_film_multi300_novae_bottle's data, drawn task-balanced. Doubling the bottle's demos
# (novae_bottle, session 46: a fourth dataset of 384 bottle-only DART demos) took the bottle from 34 to
# 74/100 nominal, but the cup and the box then closed on nothing far more often (no_grasp 86 against 25),
# and the total stayed at 340/500 nominal (240 randomized). Counted in the four datasets' meta/episodes,
# the frames of its training mix are: pick up the red cup 93,517 (13.9%), pick up the blue box 94,348
# (14.1%), move the cup 153,379 (22.9%), move the box 151,125 (22.5%), the bottle 178,371 (26.6%): the two
# short pick tasks, whose grasps failed, are drawn least. This run trains on the same four datasets with
# the same recipe and changes the sampling: `task_balance: true` draws
# each task's frames equally often (20% each; an epoch keeps its length, a task with fewer frames is
# repeated and a larger one subsampled afresh per epoch; vla.data.dataset.StepSampler's groups). So the
# pick tasks get 1.43x their draws, the bottle 0.75x (still 1.27x the share it had before its extra demos),
# the move tasks 0.88x.
# Updates: planned as novae_bottle's 17,000, but the first 600 updates ran at 0.28 s each (225-240
# samples/s), not session 46's 0.179 s. The CPU is slower today, not the sampling: the same command
# without task_balance ran 150 updates at 190-295 samples/s, and a batch of either stream takes 1-12 ms to
# build. 17,000 updates would take about 80 min, past issue 5's 60, so that run was stopped at update 600
# and restarted with 12,000 updates (about 56 min at 0.28 s; 1.17 epochs), checkpoints every 3,000.
# Selection, set before the run, on 100 validation episodes per condition (seeds 200000.., 20 per task;
# nominal plus randomized; a tie goes to the later candidate): the checkpoints at 9,000 and 12,000
# updates, and the uniform average of the weights at 6,000, 9,000 and 12,000 (what won in novae_18k).
# The candidate with the most successes is the result; the test-seed evals below name the final one, and
# a winner that is not the final one gets its own test-seed evals, added before they run.
# All else as novae_bottle: one process, 2 threads, batch 64, k = 50, no CVAE, FiLM, MiniLM, the auxiliary
# target loss, the model, seed 0, lr 3e-4 with warmup and cosine, the ensemble m = 0.1.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_randomized_1000 'only=[collect,convert]'    (randomized, 1500..)
#   vla pipeline experiment=act_film_multi300_novae_bottle 'only=[collect,convert]'       (bottle, 3000..)
#   vla pipeline experiment=act_film_multi300_novae_balanced
# Planned in session 47 before it ran.
# Measured (session 47, 2-core AMD EPYC): train 43.4 min (2,604 s, 12,000 updates, 0.217 s each on average:
# after the first few hundred the CPU was faster again, though 17,000 at that mean would still have been
# 61.5 min) plus 13 s of set-up; 1.17 epochs of 2,212 training episodes and 656,199 frames, drawn
# task-balanced (the run's first line: 91,647, 92,200, 149,925, 148,450 and 173,977 frames per task);
# validation L1 0.0254, target error 2.58 cm (novae_bottle at update 12,750: 0.0227, 2.60). Greedy, the
# ensemble m=0.1.
#   selection, validation seeds 200000.. (100 per condition, 20 per task), nominal + randomized: update
#     9,000 51 + 26 = 77; 12,000 51 + 30 = 81; the average of 6,000, 9,000 and 12,000 45 + 24 = 69. By the
#     rule the final checkpoint is the result (novae_bottle's final scored 117 on these seeds, its update
#     12,750 83).
#   test seeds from 100000, 100 per task, paired by seed (McNemar):
#   nominal: 296/500 (59.2%, CI 54.8-63.4%; cup 72, box 72, bottle 63, move cup 63, move box 26) against
#     novae_bottle's 340 (66 won, 110 lost; chi2 10.5) and novae_18k's average's 365 (62 won, 131 lost;
#     chi2 24.0). The cup's no_grasp fell from 28 to 6, but the box's rose (pick box 28 against 23, move
#     box 52 against 34). no_grasp 87, knocked_over 87 (the bottle 35), dropped 22, stopped_short 7,
#     timeout 1, wrong_object 0; 3.83 ms p50 (beside a test run).
#   randomized: 168/500 (33.6%, CI 29.6-37.9%; cup 36, box 56, bottle 26, move cup 37, move box 13)
#     against novae_bottle's 240 (49 won, 121 lost; chi2 29.7) and novae_randomized_1000's 268 (43 won,
#     143 lost; chi2 52.7); no_grasp 152 (move box 63, pick box 44, cup 33), knocked_over 129 (the bottle
#     62), stopped_short 32, dropped 12, timeout 7, wrong_object 0; 3.84 ms p50.
#   held-out paraphrases: 313/500 (62.6%, CI 58.3-66.7%; cup 65, box 85, bottle 70, move cup 71, move box
#     22) against novae_bottle's 336 (63 won, 86 lost; chi2 3.2) and its own 296 on the training wording
#     (54 won, 37 lost; chi2 2.8); wrong_object 0; 4.07 ms p50.
# Reading: worse everywhere but the cup. Two changes ran together, so this does not price the balance
# alone: the sampling, and 12,000 updates in place of 17,000. The update cut is a likely part of it: this
# run saw 1.17 passes of its data, where every single ACT checkpoint here above 330/500 nominal saw
# 1.39-1.85 (novae 1.85, novae_18k's update 9,000 1.39, novae_bottle 1.66), and its final checkpoint
# scored on the validation seeds no better than novae_bottle's mid-schedule update 12,750 (81 against
# 83). On a day when the CPU runs these updates at 0.18 s, 60 minutes allow novae_bottle's 17,000, and a
# task-balanced run at that count is what would isolate the sampling.
name: act_film_multi300_novae_balanced
root: data/experiments/act_film_multi300_novae_balanced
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
        - data/experiments/act_film_multi300_novae_bottle/lerobot
      task_balance: true
      out: ${root}/act_film
      steps: 12000
      batch_size: 64
      val_episodes: 50
      val_every: 3000
      save_every: 3000
      threads: 2
      seed: 0
  # Checkpoint selection on validation seeds (200000.., 20 per task), never on the test seeds.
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
  # The uniform average of the three checkpoints' weights (made after training, before its evals):
  #   .venv/bin/python scripts/average_checkpoints.py \
  #     data/experiments/act_film_multi300_novae_balanced/act_film/checkpoints/{006000,009000,012000} \
  #     --out data/experiments/act_film_multi300_novae_balanced/averaged
  - eval:
      checkpoint: ${root}/averaged/012000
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
      checkpoint: ${root}/averaged/012000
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
