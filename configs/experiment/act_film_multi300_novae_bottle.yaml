# @package _global_
# Issue 5: the bottle's demonstrations doubled. The knock-overs are most of the best ACT's failures, and
# the bottle most of those: act_film_multi300_novae_randomized_1000 (the no-CVAE ACT on the three DART
# datasets, 16,000 updates, its final checkpoint chosen on validation seeds) scored 337/500 nominal (bottle
# 34/100, knocked over in 63 of its 66 failures) and 268/500 randomized (bottle 29, 68 knock-overs), and the
# bottle was the weakest task of every ACT here (33-51 nominal). In its videos the hand tips the bottle
# (19 cm tall, 3 cm radius, the only tall object) on the way over and down to it: the policy's reach is less
# precise than the expert's (validation target error 2.8 cm against the bottle's 3 cm radius). The bottle
# also keeps the fewest demos: the expert drops the most DART-noised bottle episodes (144 of 200 kept in the
# nominal dataset, 75 and 77 of 100 in the randomized ones), so 296 of the 1,878 demos are bottle ones
# against 388-398 for each other task (counted in the datasets' meta/episodes). This run adds a fourth dataset of 500 bottle-only DART
# episodes (250 nominal, 250 randomized, the same noise as the others) and trains novae_randomized_1000's
# recipe on the four, 17,000 updates (about the epochs of novae_18k's update-9,000 checkpoint, its best
# nominal, on the larger set; about 50 min at 0.176 s). Selection as before, set before the run: of the
# checkpoints at 8,500, 12,750 and 17,000 updates, the one with the most successes on 100 validation
# episodes per condition (seeds 200000.., 20 per task; nominal plus randomized; the later one on a tie) is
# the result, and gets the test-seed evals if it is not the final one. Plan rule for time: if the first few
# hundred updates run slower than 0.2 s each, the steps are cut so that training stays within 60 minutes.
# All else as novae_randomized_1000: one process, 2 threads, batch 64, k = 50, no CVAE, FiLM, MiniLM, the
# auxiliary target loss, the model, seed 0, lr 3e-4 with warmup and cosine, the ensemble m = 0.1.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_randomized_1000 'only=[collect,convert]'    (randomized, 1500..)
#   vla pipeline experiment=act_film_multi300_novae_bottle
# Planned in session 46 before it ran.
name: act_film_multi300_novae_bottle
root: data/experiments/act_film_multi300_novae_bottle
stages:
  # The fourth dataset: DART demos of the bottle alone, 250 nominal (seeds 3000..) and 250 randomized
  # (seeds 3500..), disjoint from the other datasets' seeds (0..1999), the test seeds (100000..) and the
  # validation seeds (200000..).
  - collect:
      task: pick_green_bottle
      episodes: 250
      seed: 3000
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_n
  - collect:
      task: pick_green_bottle
      condition: randomized
      episodes: 250
      seed: 3500
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_r
  - convert:
      raw:
        - ${root}/episodes_n
        - ${root}/episodes_r
      out: ${root}/lerobot
      repo_id: local/act_film_multi300_novae_bottle
      seed: 0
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
        - ${root}/lerobot
      out: ${root}/act_film
      steps: 17000
      batch_size: 64
      val_episodes: 50
      val_every: 4250
      save_every: 4250
      threads: 2
      seed: 0
  # Checkpoint selection on validation seeds (200000.., 20 per task), never on the test seeds.
  - eval:
      checkpoint: ${root}/act_film/checkpoints/008500
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update8500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/008500
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update8500
  - eval:
      checkpoint: ${root}/act_film/checkpoints/012750
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update12750
  - eval:
      checkpoint: ${root}/act_film/checkpoints/012750
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update12750
  - eval:
      checkpoint: ${root}/act_film/checkpoints/017000
      task: all
      condition: nominal
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_nominal_update17000
  - eval:
      checkpoint: ${root}/act_film/checkpoints/017000
      task: all
      condition: randomized
      episodes: 100
      seed: 200000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: false
      out: ${root}/eval/select_randomized_update17000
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
