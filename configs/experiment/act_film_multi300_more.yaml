# @package _global_
# Issue 5: more demos of every task, kept in balance. act_film_multi300_novae_bottle doubled the bottle's
# demos (384 more, 2,262 in all): the bottle rose from 34 to 74/100 nominal, but the cup, the box and move
# box lost grasps and overall success did not move (340/500 nominal, 240/500 randomized); its reading was
# that the next data should keep the tasks balanced. Counted in the four datasets' meta/episodes, the bottle
# has 680 demos and each other task 388-398. This run adds a fifth dataset of 800 DART episodes of the four
# other tasks, 100 nominal and 100 randomized each (the expert keeps nearly all of them: 797 of 800
# nominal and 393 of 400 randomized non-bottle episodes in the existing datasets), so each task ends at
# about 580-680 demos and the nominal scenes of every task gain about half again. Training drawing
# task-balanced from tilted data was measured (act_film_multi300_novae_balanced, 296/500): this run
# balances the data itself and draws uniformly, as novae_bottle did.
# Seeds: nominal 4000.. (cup 4000, box 4100, move cup 4200, move box 4300) and randomized 4500.. (4500,
# 4600, 4700, 4800), disjoint from the other datasets' seeds (0..1999, 3000..3749), the test seeds
# (100000..) and the validation seeds (200000..).
# Train: novae_bottle's recipe on the five datasets, 17,000 updates (about 1.2 epochs of about 3,000
# training episodes; novae_bottle's 17,000 took 50.6 min at 0.179 s). Rate rule, set before the run: if
# updates 10-310 average more than 0.19 s, the steps are cut to the thousands that fit 57 min at that rate,
# committed before the restart. Selection, set before the run: the final checkpoint is the result, with no
# selection evals (this session has no time for them; on novae_bottle's larger data the final checkpoint
# was the validation seeds' choice, 117 against 73 and 83 for the earlier ones). All else as novae_bottle:
# one process, 2 threads, batch 64, k = 50, no CVAE, FiLM, MiniLM, the auxiliary target loss, the model,
# seed 0, lr 3e-4 with warmup and cosine, the ensemble m = 0.1, the 500 test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                  (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'     (randomized, 1000..)
#   vla pipeline experiment=act_film_multi300_randomized_1000 'only=[collect,convert]'    (randomized, 1500..)
#   vla pipeline experiment=act_film_multi300_novae_bottle 'only=[collect,convert]'       (the bottle, 3000..)
#   vla pipeline experiment=act_film_multi300_more
# Planned in session 50 before it ran.
# The rate rule cut the run (session 50): updates 10-310 averaged 0.221 s (610-910: 0.248 s, 10-920: 0.230
# s; nothing else running). At 0.221 s, 15,000 updates fit 57 min, but at 0.230 s they take 57.5 min and at
# the later window's 0.248 s 62 min, over the hour, so the steps are cut to 14,000 (about 1.0 epoch; 53.7
# min at 0.230 s), checkpoints every 3,500. The first run was stopped at about update 1,000 and deleted;
# this cut was committed before the restart.
# The restart ran faster: updates 310-1,010 averaged 0.135 s and 1,010-3,010 0.139 s (the first 300 of
# either run, 0.22-0.25 s, read the new dataset from a cold page cache). So the rule's window measured the
# disk, not the update: the second run was stopped at update 3,750 (its only result seen, the validation
# L1 at update 3,500, 0.0327), deleted, and the steps set to 22,000 (about 1.54 epochs, near novae_bottle's
# 1.66; 51 min at 0.139 s, 59 min at 0.16 s), checkpoints every 5,500, committed before the third start.
# The third start ran slower again, with the CPU busy (no I/O wait) and the CPU time per update rising:
# 0.16-0.17 s over updates 10-410, then 0.19-0.235 s per 200 updates up to 1,810. At 0.21 s, 22,000 updates
# would take 77 min. It was stopped at update about 2,000 (no validation reached) and deleted, and the
# steps set to 15,000 (about 1.05 epochs; 59 min at 0.235 s, 34 min at 0.135 s), checkpoints every
# 3,750, committed before the fourth start.
# Measured (session 50, 2-core AMD EPYC): the fifth dataset: the expert kept 788 of 800 (nominal: cup 99,
# box 100, move cup 100, move box 100; randomized: 99, 100, 99, 91), 244,326 frames; the eight collects and
# the convert took about 35 min. The five datasets hold 3,050 demos (915,066 frames): the bottle 680, move
# cup 597, box 596, cup 594, move box 583. Train (nothing else running) 47.5 min (2,849 s, 15,000 updates,
# 0.190 s each, about 1.07 epochs of 3,000 training episodes) plus 12 s of set-up, within issue 5's 60
# minutes; 956,017 parameters; validation (50 episodes) L1 0.0342, 0.0287, 0.0273, 0.0242 at updates
# 3,750, 7,500, 11,250, 15,000 (target error 2.80 cm at the end). Greedy, the ensemble m = 0.1, the final
# checkpoint (the rule set before the run), the test seeds from 100000, 100 per task, paired by seed:
#   nominal: 414/500 (82.8%, CI 79.2-85.9%; cup 84, box 100, bottle 79, move cup 88, move box 63) against
#     novae_18k's average's 365 (by seed this run won 100, lost 51; McNemar chi2 15.3) and novae_bottle's
#     340 (112 won, 38 lost; chi2 35.5); knocked_over 45 (the bottle 21, the cup 11, move cup 10, move box
#     3), no_grasp 18, dropped 12, stopped_short 10, timeout 1, wrong_object 0; 3.11 ms p50, 4.49 ms p95
#     per call. Issue 5's 80% nominal: met.
#   randomized: 276/500 (55.2%, CI 50.8-59.5%; cup 42, box 85, bottle 40, move cup 64, move box 45) against
#     novae_randomized_1000's 268 (91 won, 83 lost; chi2 0.3), novae_18k's average's 260 (90 won, 74 lost;
#     chi2 1.4) and novae_bottle's 240 (94 won, 58 lost; chi2 8.1); knocked_over 128 (the bottle 55, the
#     cup 32, move cup 28), no_grasp 66, stopped_short 18, dropped 9, timeout 2, wrong_object 1; 3.63 ms
#     p50. Issue 5's 60% randomized: not reached.
#   held-out paraphrases (the stage added after the nominal eval, before it ran): 389/500 (77.8%, CI
#     74.0-81.2%; cup 77, box 96, bottle 66, move cup 89, move box 61) against its own 414 on the training
#     wording (this eval won 31, lost 56; chi2 6.6) and novae_randomized_1000's 346 (95 won, 52 lost; chi2
#     12.0); knocked_over 68, no_grasp 22, stopped_short 11, dropped 10, wrong_object 0; 3.83 ms p50 (16.8 ms
#     p95: a fresh-clone test run shared the CPU). Issue 5's 50%: met.
# Reading: balanced data for every task lifted nominal success by 49 over the best before it, each task
# but the box (already 96-100) gaining; the randomized scenes gained little and stay knock-over bound.
name: act_film_multi300_more
root: data/experiments/act_film_multi300_more
# The four datasets its train stage reads beside its own (vla pipeline rebuilds them first, reusing what is done).
needs:
  - experiment: tiny_aux_multi300
    only: [collect, convert]
  - experiment: act_film_multi300_randomized_mix
    only: [collect, convert]
  - experiment: act_film_multi300_randomized_1000
    only: [collect, convert]
  - experiment: act_film_multi300_novae_bottle
    only: [collect, convert]
stages:
  - collect: &collect
      task: pick_red_cup
      episodes: 100
      seed: 4000
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_n_pick_red_cup
  - collect:
      <<: *collect
      task: pick_blue_box
      seed: 4100
      out: ${root}/episodes_n_pick_blue_box
  - collect:
      <<: *collect
      task: move_cup_left
      seed: 4200
      out: ${root}/episodes_n_move_cup_left
  - collect:
      <<: *collect
      task: move_box_right
      seed: 4300
      out: ${root}/episodes_n_move_box_right
  - collect: &collect_randomized
      task: pick_red_cup
      condition: randomized
      episodes: 100
      seed: 4500
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_r_pick_red_cup
  - collect:
      <<: *collect_randomized
      task: pick_blue_box
      seed: 4600
      out: ${root}/episodes_r_pick_blue_box
  - collect:
      <<: *collect_randomized
      task: move_cup_left
      seed: 4700
      out: ${root}/episodes_r_move_cup_left
  - collect:
      <<: *collect_randomized
      task: move_box_right
      seed: 4800
      out: ${root}/episodes_r_move_box_right
  - convert:
      raw:
        - ${root}/episodes_n_pick_red_cup
        - ${root}/episodes_n_pick_blue_box
        - ${root}/episodes_n_move_cup_left
        - ${root}/episodes_n_move_box_right
        - ${root}/episodes_r_pick_red_cup
        - ${root}/episodes_r_pick_blue_box
        - ${root}/episodes_r_move_cup_left
        - ${root}/episodes_r_move_box_right
      out: ${root}/lerobot
      repo_id: local/act_film_multi300_more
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
        - ${root}/lerobot
      out: ${root}/act_film
      steps: 15000
      batch_size: 64
      val_episodes: 50
      val_every: 3750
      save_every: 3750
      threads: 2
      seed: 0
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
  # Added in session 50 before it ran, after the nominal test eval: the same final checkpoint on the
  # held-out paraphrases (instructions never seen in training), for issue 5's third condition.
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
