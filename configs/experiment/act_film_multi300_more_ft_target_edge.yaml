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
name: act_film_multi300_more_ft_target_edge
root: data/experiments/act_film_multi300_more_ft_target_edge
stages:
  - collect:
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
      task: pick_blue_box
      condition: randomized_target_edge
      episodes: 240
      seed: 7300
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_t_pick_blue_box
  - collect:
      task: pick_green_bottle
      condition: randomized_target_edge
      episodes: 240
      seed: 7600
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_t_pick_green_bottle
  - collect:
      task: move_cup_left
      condition: randomized_target_edge
      episodes: 240
      seed: 7900
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_t_move_cup_left
  - collect:
      task: move_box_right
      condition: randomized_target_edge
      episodes: 240
      seed: 8200
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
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
