# @package _global_
# Issue 5: the multi-task ACT with more passes over its data, bought with data parallelism on the CPU.
# act_film_multi300_novae, the best ACT (348/500 nominal, 242/500 randomized), trained 12,000 updates
# (1.86 epochs) in 48.8 min; each gain of ACT here came with more passes (0.87 epochs: 219/500, 1.55: 313,
# 1.86: 348). Timed in session 44 (a synthetic batch 64, forward + backward + AdamW, fresh processes,
# nothing else running): one process with 2 threads 221 ms per update, with 1 thread 240 ms (the second
# thread buys 1.09x: the ops are too small to split), two DDP processes of one thread each on 32 samples
# (gloo all-reduce) 133 ms, 1.66x faster for the same global batch. This run is novae with that one change
# and the updates it buys: `nproc: 2` (the pipeline launches the stage with torchrun; `batch_size: 32` per
# process, so the global batch stays 64, drawn as one batch and split between the ranks; lr 3e-4 as given,
# `lr_scaling=none`; threads 1 per process) and 20,000 updates in place of 12,000 (about 3.1 epochs; at
# the planned 0.15 s per update, about 50 min). All else as novae: the two datasets (941 nominal + 468
# randomized DART demos), k = 50, no CVAE, the model, seed 0, warmup and cosine, the ensemble m = 0.1, the
# 500 test seeds from 100000.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'                (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix 'only=[collect,convert]'   (the randomized one)
#   vla pipeline experiment=act_film_multi300_novae_ddp
# Planned in session 44 before it ran.
name: act_film_multi300_novae_ddp
root: data/experiments/act_film_multi300_novae_ddp
stages:
  - train:
      nproc: 2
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
      out: ${root}/act_film
      steps: 20000
      batch_size: 32
      lr_scaling: none
      val_episodes: 50
      val_every: 5000
      save_every: 5000
      threads: 1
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
