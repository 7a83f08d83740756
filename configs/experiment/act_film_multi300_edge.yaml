# @package _global_
# Issue 5: demonstrations at the far spots. Session 51 read act_film_multi300_more's 500 randomized test
# episodes against what each seed's scene drew (scripts/eval_factors.py): success falls with the target's
# offset from its nominal spot, 0.79 / 0.64 / 0.47 / 0.30 in the quartiles of max(|dx|, |dy|) (0-7, 7-9.5,
# 9.5-12, 12-15 cm), and the far reach (x above 0.51 m) scores 0.34; hue, light and camera jitter move it
# by no more than the noise (0.49-0.62 in every quartile). Nominal never draws beyond +-10 cm, so the band
# from 10 to 15 cm is covered only by the randomized demos, at about a third of the density of the inner
# square (about 850 demos over 500 cm2 against about 2,200 over 400 cm2). This run adds a sixth dataset of
# 600 DART episodes drawn only in that band (condition=randomized_edge: randomized with min_offset 0.10,
# every object outside the inner square), 120 per task, so each task keeps its balance (about 700-800 demos)
# and the band's density about doubles. Seeds 5000.. (cup 5000, box 5150, bottle 5300, move cup 5450, move
# box 5600), disjoint from the other datasets' seeds (0..1999, 3000..3749, 4000..4899), the test seeds
# (100000..) and the validation seeds (200000..).
# Train: act_film_multi300_more's recipe unchanged on the six datasets, 15,000 updates (about 0.9 epochs of
# about 3,600 training episodes; act_film_multi300_more's 15,000 took 47.5 min at 0.190 s). Rate rule, set
# before the run: if updates 1,010-2,010 average more than 0.235 s (15,000 would then pass 59 min), the
# steps are cut to the thousands that fit 57 min at that rate, committed before the restart. Selection, set
# before the run: the final checkpoint is the result, no selection evals. The test evals run randomized
# first (the open target), then nominal and the held-out paraphrases, all greedy with the ensemble m = 0.1
# on the 500 test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_randomized_1000 'only=[collect,convert]'    (randomized, 1500..)
#   vla pipeline experiment=act_film_multi300_novae_bottle 'only=[collect,convert]'       (the bottle, 3000..)
#   vla pipeline experiment=act_film_multi300_more 'only=[collect,convert]'               (4000..)
#   vla pipeline experiment=act_film_multi300_edge
# Planned in session 51 before it ran.
# Amended before the convert ran (nothing measured): the session had more time than first planned, so the
# band gets 1,200 demos, not 600: five more collects of 120 (seeds 6000, 6150, 6300, 6450, 6600), 240 per
# task, about 2.4 times the band's density before; and 16,000 updates (about 0.85 epochs of about 4,200
# training episodes; 51 min at 0.190 s). The rate rule becomes: if updates 1,010-2,010 average more than
# 0.22 s (16,000 would then pass 58.7 min), the steps are cut to the thousands that fit 57 min at that
# rate, committed before the restart. The first run of the first collect was stopped at 119 of 120
# episodes to make this change, and resumed.
# Amended during the collects, before the train ran: the six datasets' frame caches come to about 30 GB
# against 23 GB of memory, so about a third of each batch's frames miss the page cache, and a cold random
# frame read measured 1.36 ms here (about 60 ms per batch of 128 frames, in the loop). So the train stage
# builds each batch one update ahead in a background thread (num_workers: 1). The batches are the same
# (each update's rows come from the step's sampler, and get_batch draws nothing random); only the wait
# overlaps the update.
# The first train start ran at 0.36 s per update over updates 10-310 and 0.31 s over 310-610 (process CPU
# 0.65 and 0.56 s), with the disk reading 450-520 MB/s: the kernel's read-ahead read 133 KiB per 12 KiB
# frame missed, churning the page cache. It was stopped at about update 830 (no validation reached) and
# deleted; the frame caches are now mapped with MADV_RANDOM (vla/data/dataset.py), which reads 4 KiB per
# missed frame page instead. The batches and the plan are otherwise unchanged; the rate rule applies to
# the restart.
# The rate rule cut the run: the restart (disk reads down from about 500 to about 3 MB/s, the process's
# CPU busy on the update itself) averaged 0.285 s over updates 10-310, 0.248 s over 310-1,010 and 0.237 s
# over 1,010-2,010 (process CPU 0.47 s per update, against 0.37 s for act_film_multi300_more's steady
# state: the CPU is slower today), so the steps are cut to 14,000 (55.3 min at 0.237 s; about 0.75 epochs),
# checkpoints every 3,500. The run was stopped at update 2,100 (no validation reached) and deleted; this
# cut was committed before the third start.
# Measured (session 51, 2-core AMD EPYC): the sixth dataset: the expert kept 1,126 of 1,200 (cup 236, box 235,
# bottle 195, move cup 236, move box 224 of 240 each), 338,535 frames; the ten collects took about 14 min and
# the convert about 29 min. The six datasets hold 4,176 demos (1,253,601 frames). Train (nothing else running)
# 47.9 min (2,875 s, 14,000 updates, 0.205 s each, about 0.75 epochs) plus 13 s of set-up; validation L1
# 0.0300, 0.0237, 0.0215, 0.0208 at updates 3,500, 7,000, 10,500, 14,000 (target error 2.58 cm). The final
# checkpoint, greedy, the ensemble m = 0.1, the test seeds from 100000, 100 per task, paired by seed:
#   randomized: 215/500 (43.0%, CI 38.7-47.4%; cup 58, box 56, bottle 30, move cup 44, move box 27) against
#     act_film_multi300_more's 276 (by seed this run won 76, lost 137; McNemar chi2 16.9); knocked_over 170,
#     no_grasp 63 (the box 38), stopped_short 28, dropped 17, timeout 5, wrong_object 2; 3.16 ms p50. By the
#     target's offset (scripts/eval_factors.py): 0.42, 0.45, 0.45, 0.41 in the four quarters, against 0.79,
#     0.64, 0.47, 0.30; the band (offset at least 10 cm) 89 of its 214 episodes against 72, the inner square
#     126 of 286 against 204.
#   nominal: 253/500 (50.6%, CI 46.2-55.0%; cup 66, box 70, bottle 32, move cup 54, move box 31) against 414
#     (19 won, 180 lost; chi2 128.6); knocked_over 164, no_grasp 48, stopped_short 18, dropped 17,
#     wrong_object 0; 3.62 ms p50 (16.4 ms p95: a fresh-clone test run shared the CPU).
#   held-out paraphrases: not run (stopped before it started; this policy meets neither target above).
# Reading: the band demos lifted the band a little and pulled every other scene down, nominal most. In all of
# them every object sits far from its spot, a layout no nominal or randomized seed draws, in a quarter of the
# training demos; that is the likelier cause than the 0.75 epochs. Issue 5's 60% randomized: not reached.
name: act_film_multi300_edge
root: data/experiments/act_film_multi300_edge
stages:
  - collect: &collect_randomized_edge
      task: pick_red_cup
      condition: randomized_edge
      episodes: 120
      seed: 5000
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_e_pick_red_cup
  - collect:
      <<: *collect_randomized_edge
      task: pick_blue_box
      seed: 5150
      out: ${root}/episodes_e_pick_blue_box
  - collect:
      <<: *collect_randomized_edge
      task: pick_green_bottle
      seed: 5300
      out: ${root}/episodes_e_pick_green_bottle
  - collect:
      <<: *collect_randomized_edge
      task: move_cup_left
      seed: 5450
      out: ${root}/episodes_e_move_cup_left
  - collect:
      <<: *collect_randomized_edge
      task: move_box_right
      seed: 5600
      out: ${root}/episodes_e_move_box_right
  - collect:
      <<: *collect_randomized_edge
      seed: 6000
      out: ${root}/episodes_e2_pick_red_cup
  - collect:
      <<: *collect_randomized_edge
      task: pick_blue_box
      seed: 6150
      out: ${root}/episodes_e2_pick_blue_box
  - collect:
      <<: *collect_randomized_edge
      task: pick_green_bottle
      seed: 6300
      out: ${root}/episodes_e2_pick_green_bottle
  - collect:
      <<: *collect_randomized_edge
      task: move_cup_left
      seed: 6450
      out: ${root}/episodes_e2_move_cup_left
  - collect:
      <<: *collect_randomized_edge
      task: move_box_right
      seed: 6600
      out: ${root}/episodes_e2_move_box_right
  - convert:
      raw:
        - ${root}/episodes_e_pick_red_cup
        - ${root}/episodes_e_pick_blue_box
        - ${root}/episodes_e_pick_green_bottle
        - ${root}/episodes_e_move_cup_left
        - ${root}/episodes_e_move_box_right
        - ${root}/episodes_e2_pick_red_cup
        - ${root}/episodes_e2_pick_blue_box
        - ${root}/episodes_e2_pick_green_bottle
        - ${root}/episodes_e2_move_cup_left
        - ${root}/episodes_e2_move_box_right
      out: ${root}/lerobot
      repo_id: local/act_film_multi300_edge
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
        - data/experiments/act_film_multi300_novae_bottle/lerobot
        - data/experiments/act_film_multi300_more/lerobot
        - ${root}/lerobot
      out: ${root}/act_film
      steps: 14000
      batch_size: 64
      val_episodes: 50
      val_every: 3500
      save_every: 3500
      threads: 2
      num_workers: 1
      seed: 0
  # The test seeds (100000.., 100 per task): the final checkpoint, randomized first.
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
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1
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
