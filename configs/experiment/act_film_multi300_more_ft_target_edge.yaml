# @package _global_
# Issue 5's 60% randomized: far-band demos that move the target alone, as a fine-tune of the best policy.
# act_film_multi300_more_ft_edge (session 52) fine-tuned act_film_multi300_more (414 nominal, 276 randomized)
# for 3,000 updates on its five datasets plus act_film_multi300_edge's 1,126 band demos, in which every
# object lies 10-15 cm from its spot: randomized rose to 293/500 (the band 109/214 against 72, the inner
# square 184/286 against 204). In those demos the distractors are far too, a layout no test scene draws.
# This run changes that one thing: 1,200 new DART episodes under condition=randomized_target_edge (the task
# object alone in the 10-15 cm band, the other objects, hues, lights and cameras as randomized), 240 per
# task, seeds 7000.. (cup 7000, box 7300, bottle 7600, move cup 7900, move box 8200), disjoint from the
# other datasets' seeds (0..1999, 3000..3749, 4000..4899, 5000..5719, 6000..6719), the test seeds
# (100000..) and the validation seeds (200000..). They take the place of act_film_multi300_edge's dataset in
# the fine-tune; all else as act_film_multi300_more_ft_edge: init_from act_film_multi300_more's final
# checkpoint, 3,000 updates, lr 1e-4 (warm-up 100, cosine to 1e-5), batch 64, threads 2, num_workers 1,
# seed 0, 50 validation episodes drawn from the six datasets; the final checkpoint is the result. Time rule
# as there: act_film_multi300_more's 2,861 s plus this run's must stay within 3,600 s, or the result is
# reported and does not count for issue 5; rate rule as there (update 510 after more than 125 s: stop,
# delete, cut the steps to fit 700 s, committed before the restart). Eval: greedy, the ensemble m = 0.1,
# the 500 test seeds from 100000: randomized, then nominal, then held-out paraphrases.
#   vla pipeline experiment=act_film_multi300_more_ft_target_edge
# (needs the five datasets and act_film_multi300_more's final checkpoint: act_film_multi300_more's header
# lists the commands that rebuild them.)
# Planned in session 52 before it ran, after act_film_multi300_more_ft_edge's randomized eval and before its
# nominal one.
# Measured (session 52, 2-core AMD EPYC): the expert kept 1,117 of the 1,200 (cup 236, box 236, bottle 184,
# move cup 237, move box 224; the bottle in the band is the expert's hardest scene), 337,797 frames; the
# five collects took 25 min (the first two beside the previous experiment's eval) and the convert 26 min;
# the new frame cache was built (2 min) before the train stage, outside its clock. Six datasets: 4,167 demos,
# 1,252,863 frames. Train (nothing else running) 725 s (3,000 updates, 0.236 s each; update 510 at 113 s,
# so the rate rule did not fire) plus 15 s of set-up; with act_film_multi300_more's 2,861 s that is 3,601 s,
# 1.4 s over issue 5's hour, so by the time rule this result does not count for issue 5. Validation L1
# 0.0231 and 0.0222 at 1,500 and 3,000 (target error 2.65 cm). Greedy, the ensemble m = 0.1, the final
# checkpoint, the test seeds from 100000, paired by seed:
#   randomized: 299/500 (59.8%, CI 55.4-64.0%; cup 58, box 87, bottle 35, move cup 74, move box 45) against
#     act_film_multi300_more's 276 (by seed this run won 76, lost 53; McNemar chi2 3.8) and
#     act_film_multi300_more_ft_edge's 293 (41 won, 35 lost; chi2 0.3); the band 109/214 (as ft_edge; 72
#     before), the inner square 190/286 (ft_edge 184, before 204); knocked_over 133 (the bottle 63),
#     no_grasp 42, stopped_short 14, dropped 11, timeout 1, wrong_object 0; 3.08 ms p50, 4.30 ms p95.
#   nominal: 348/500 (69.6%, CI 65.4-73.5%; cup 72, box 92, bottle 48, move cup 85, move box 51) against 414
#     (16 won, 82 lost; chi2 43.1) and ft_edge's 335 (40 won, 27 lost; chi2 2.1); knocked_over 100 against
#     45, no_grasp 30, dropped 16, stopped_short 4, timeout 2, wrong_object 0; 3.59 ms p50 (a fresh-clone
#     test run shared the CPU).
#   held-out paraphrases: not run (stopped at its start: the policy misses 80% nominal).
# Reading: moving the target alone kept the band's gain and gave back little of the inner square (190
# against 184), but nominal stays far below the start (348 against 414), so the nominal loss does not come
# from the far distractors. Whether it comes from the share of far targets (27% of the frames) or from the
# fine-tune itself (lr 1e-4 again after the first run's 3e-5 end) is not separated: a fine-tune on the five
# datasets alone would. One short of 300 randomized and 1.4 s over the hour, this is not issue 5's policy.
name: act_film_multi300_more_ft_target_edge
root: data/experiments/act_film_multi300_more_ft_target_edge
# Its start checkpoint and the five datasets (vla pipeline rebuilds them first, reusing what is done).
needs:
  - experiment: act_film_multi300_more
    only: [collect, convert, train]
stages:
  - collect: &collect_randomized_target_edge
      task: pick_red_cup
      condition: randomized_target_edge
      episodes: 240
      seed: 7000
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_t_pick_red_cup
  - collect:
      <<: *collect_randomized_target_edge
      task: pick_blue_box
      seed: 7300
      out: ${root}/episodes_t_pick_blue_box
  - collect:
      <<: *collect_randomized_target_edge
      task: pick_green_bottle
      seed: 7600
      out: ${root}/episodes_t_pick_green_bottle
  - collect:
      <<: *collect_randomized_target_edge
      task: move_cup_left
      seed: 7900
      out: ${root}/episodes_t_move_cup_left
  - collect:
      <<: *collect_randomized_target_edge
      task: move_box_right
      seed: 8200
      out: ${root}/episodes_t_move_box_right
  - convert:
      raw:
        - ${root}/episodes_t_pick_red_cup
        - ${root}/episodes_t_pick_blue_box
        - ${root}/episodes_t_pick_green_bottle
        - ${root}/episodes_t_move_cup_left
        - ${root}/episodes_t_move_box_right
      out: ${root}/lerobot
      repo_id: local/act_film_multi300_more_ft_target_edge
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
      init_from: data/experiments/act_film_multi300_more/act_film/checkpoints/015000
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/act_film_multi300_randomized_mix/lerobot
        - data/experiments/act_film_multi300_randomized_1000/lerobot
        - data/experiments/act_film_multi300_novae_bottle/lerobot
        - data/experiments/act_film_multi300_more/lerobot
        - ${root}/lerobot
      out: ${root}/act_film
      steps: 3000
      lr: 1.0e-4
      warmup_steps: 100
      batch_size: 64
      val_episodes: 50
      val_every: 1500
      save_every: 1500
      threads: 2
      num_workers: 1
      seed: 0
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
