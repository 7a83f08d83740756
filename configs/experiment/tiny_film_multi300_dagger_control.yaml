# @package _global_
# Issue 5 on CPU, multi-task: the control for tiny_film_multi300_dagger. That run fine-tuned
# tiny_film_multi300_2core's 018000 on 437 DAgger episodes (6,000 updates at lr 1e-4) and scored 25/500
# with the ensemble against the base's 59/500. This run fine-tunes the same checkpoint with the same
# schedule on the base run's own expert demonstrations (tiny_aux_multi300's dataset), to tell the DAgger
# data apart from the extra updates. Planned in session 25 after the DAgger eval, before it ran; evaluated
# on the first 150 test episodes (seeds 100000..100149, 30 per task), where the base scores 19/150 and the
# DAgger fine-tune 5/150.
#   vla pipeline experiment=tiny_film_multi300_dagger_control
# Measured (session 25, 2-core machine, nothing else running): 6,000 updates in 12.4 min; validation CE
# 1.032 (the base's 1.047), target error 2.07 cm (2.12). Ensemble m=0.1, test seeds 100000..100149:
#   20/150 (CI 8.8-19.7%; box 16, cup 4; touched 97, grasped 29) against the base's 19/150 (touched 95,
#   grasped 27) on the same episodes: more updates on the expert data change nothing.
#   tiny_film_multi300_dagger's fine-tune on the same episodes: 5/150 at 6,000 updates (touched 67,
#   grasped 6), 2/150 at 2,000 (CI 0.4-4.7%; touched 22, grasped 3; no_grasp 137):
#   vla eval checkpoint=data/experiments/tiny_film_multi300_dagger/tiny_tokens_film/checkpoints/002000
#     task=all condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_dagger/eval/nominal_ensemble0.1_002000_150
#   So the DAgger data, not the extra updates, made the policy worse.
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
