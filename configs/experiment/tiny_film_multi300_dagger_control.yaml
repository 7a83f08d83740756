# @package _global_
# Issue 5 on CPU, multi-task: the control for tiny_film_multi300_dagger. That run fine-tuned
# tiny_film_multi300_2core's 018000 on 437 DAgger episodes (6,000 updates at lr 1e-4) and scored 25/500
# with the ensemble against the base's 59/500. This run fine-tunes the same checkpoint with the same
# schedule on the base run's own expert demonstrations (tiny_aux_multi300's dataset), to tell the DAgger
# data apart from the extra updates. Planned in session 25 after the DAgger eval, before it ran; evaluated
# on the first 150 test episodes (seeds 100000..100149, 30 per task), where the base scores 19/150 and the
# DAgger fine-tune 5/150.
#   vla pipeline experiment=tiny_film_multi300_dagger_control
name: tiny_film_multi300_dagger_control
root: data/experiments/tiny_film_multi300_dagger_control
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      init_from: data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/tiny_tokens_film
      steps: 6000
      lr: 1.0e-4
      warmup_steps: 100
      batch_size: 64
      val_episodes: 50
      val_every: 2000
      save_every: 2000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_150
