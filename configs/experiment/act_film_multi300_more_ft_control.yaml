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
name: act_film_multi300_more_ft_control
root: data/experiments/act_film_multi300_more_ft_control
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
