# @package _global_
# The control of session 52's two fine-tunes. act_film_multi300_more_ft_edge and ..._ft_target_edge
# fine-tuned act_film_multi300_more (414/500 nominal) for 3,000 updates at lr 1e-4 on its five datasets plus
# far-band demos (27% of the frames); both fell to 335-348/500 nominal. This run is the same fine-tune on the
# five datasets alone, so it tells whether the fine-tune itself (the renewed learning rate) or the far-band
# data costs the nominal scenes. All else as act_film_multi300_more_ft_edge (init_from its final checkpoint,
# 3,000 updates, lr 1e-4 with warm-up 100 and cosine to 1e-5, batch 64, threads 2, num_workers 1, seed 0,
# the final checkpoint), the same time and rate rules. Eval: nominal first (the question), then randomized.
#   vla pipeline experiment=act_film_multi300_more_ft_control
# Planned in session 52 before it ran, after the two fine-tunes' results.
# Measured (session 52, 2-core AMD EPYC, nothing else running during training): train 654 s (3,000 updates;
# update 510 at 101 s) plus 11 s of set-up, 3,526 s (58.8 min) with the first run. Validation (the same 50
# episodes as act_film_multi300_more) L1 0.0254 at 1,500 and 0.0239 at 3,000 (the start: 0.0242). Nominal,
# test seeds from 100000: 381/500 (76.2%, CI 72.3-79.7%; cup 78, box 98, bottle 63, move cup 80, move box
# 62) against the start's 414 (20 won, 53 lost; McNemar chi2 14.0) and ft_target_edge's 348 (51 won, 18 lost;
# chi2 14.8); knocked_over 79, dropped 18, no_grasp 14, stopped_short 8, wrong_object 0; 2.98 ms p50. The
# randomized eval was stopped at its start (the session's time). Reading: the renewed learning rate alone
# costs 33 nominal successes, and the far-band data another 33-46; both halves of the loss are real.
name: act_film_multi300_more_ft_control
root: data/experiments/act_film_multi300_more_ft_control
# Its start checkpoint and the five datasets (vla pipeline rebuilds them first, reusing what is done).
needs:
  - experiment: act_film_multi300_more
    only: [collect, convert, train]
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
      init_from: data/experiments/act_film_multi300_more/act_film/checkpoints/015000
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/act_film_multi300_randomized_mix/lerobot
        - data/experiments/act_film_multi300_randomized_1000/lerobot
        - data/experiments/act_film_multi300_novae_bottle/lerobot
        - data/experiments/act_film_multi300_more/lerobot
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
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1
