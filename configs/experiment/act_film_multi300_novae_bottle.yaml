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
# Measured (session 46, 2-core AMD EPYC): the fourth dataset: the expert kept 193 of 250 nominal and 191 of
# 250 randomized bottle episodes (384 demos, 100,642 frames; collect 400 + 461 s, convert 606 s, beside
# other evals), so 680 of the 2,262 demos are bottle ones. Train (nothing else running) 50.6 min (3,037 s,
# 17,000 updates, 0.179 s each, 1.66 epochs of 2,212 training episodes and 656,199 frames) plus 37 s of
# set-up, within issue 5's 60 minutes; validation (50 episodes of the four datasets) L1 0.0231, target
# error 2.45 cm. Greedy, the ensemble m=0.1.
#   selection, validation seeds 200000.. (100 per condition, 20 per task), nominal + randomized: update
#     8,500 44 + 29 = 73; 12,750 41 + 42 = 83; 17,000 65 + 52 = 117. By the rule the final checkpoint is the
#     result (novae_randomized_1000's final scored the same 63 + 54 = 117 on these seeds).
#   test seeds from 100000, 100 per task, paired by seed (McNemar):
#   nominal: 340/500 (68.0%, CI 63.8-71.9%; cup 56, box 77, bottle 74, move cup 89, move box 44) against
#     novae_randomized_1000's 337 (109 won, 106 lost; chi2 0.0) and novae_18k's average's 365 (92 won, 117
#     lost; chi2 2.8). The bottle went from 34 to 74 and its knock-overs from 63 to 24, but the short
#     objects lost grasps: no_grasp 86 against 25 (cup 28 against 1, box 23 against 13, move box 34 against
#     8). knocked_over 46 in all (110), stopped_short 17, dropped 9, timeout 2, wrong_object 0; 3.27 ms p50.
#   randomized: 240/500 (48.0%, CI 43.7-52.4%; cup 26, box 65, bottle 50, move cup 74, move box 25) against
#     novae_randomized_1000's 268 (95 won, 123 lost; chi2 3.3): the bottle 29 to 50, the cup 50 to 26 and
#     move box 52 to 25; no_grasp 125 against 39 (cup 47 against 5, box 34 against 10, move box 39 against
#     19), knocked_over 100 against 162, stopped_short 26, dropped 7, wrong_object 1; 3.22 ms p50.
#   held-out paraphrases: 336/500 (67.2%, CI 63.0-71.2%; cup 65, box 80, bottle 59, move cup 87, move box
#     45) against novae_randomized_1000's 346 (80 won, 90 lost; chi2 0.5) and its own 340 on the training
#     wording (50 won, 54 lost); wrong_object 0; 2.68 ms p50.
# Reading: the doubled bottle demos fixed most of the bottle's knock-overs, so data was what the bottle
# lacked; but the short objects (cup and box, grasped at 5 cm against the bottle's 11) now close on
# nothing far more often (a likely reason, not measured here: the grasp height the policy learned moved
# toward the bottle's). Overall nominal success did not move and randomized success fell. The next data should keep the tasks balanced
# (as many extra demos of the other tasks) rather than tilt them.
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
