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
