# @package _global_
# Issue 5 on CPU, multi-task: fine-tune tiny_film_multi300_time's 18,000-update checkpoint (the episode
# time as an input, seed 0) on the expert demonstrations alone.
# The control of tiny_film_multi300_time_dagger_agg (the same fine-tune with the DAgger round), as
# tiny_film_multi300_dagger_control is of tiny_film_multi300_dagger_agg.
#   vla pipeline experiment=tiny_film_multi300_time_dagger_control
# Fine-tune as tiny_film_multi300_dagger_agg and _control: 6,000 updates at lr 1e-4 (100 warm-up, cosine),
# batch 64, seed 0, threads=2; the policy config of tiny_film_multi300_time. Eval: greedy with the temporal
# ensemble (m=0.1), the first 150 test episodes from seed 100000.
# Planned in session 27, before it ran and after tiny_film_multi300_time scored 6/150 on these episodes
# (tiny_film_multi300_2core, without the time, 19/150): the question is whether DAgger helps a policy
# that can represent its labels, against the same fine-tune without them.
# Measured (session 27, 2-core machine): fine-tune 6,000 updates in 23.9 min (a test suite shared the CPU
#   for 6 of them); validation CE 0.995 (its start 1.013), target error 2.05 cm.
#   Closed loop, ensemble m=0.1, the first 150 test episodes: 10/150 (6.7%, CI 3.7-11.8%; cup 3, box 6,
#   move cup 1, the other two tasks 0); knocked_over 57, no_grasp 66, stopped_short 10, dropped 5, timeout
#   2; the target was touched in 133 episodes and grasped in 25. 441 policy calls per episode, 2.5 ms p50.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_time_dagger_control/tiny_tokens_film task=all
#     condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_time_dagger_control/eval/nominal_ensemble0.1_150
#   Against the DAgger round's 7/150 and the start's 6/150 (tiny_film_multi300_time_dagger_agg has the
#   reading).
name: tiny_film_multi300_time_dagger_control
root: data/experiments/tiny_film_multi300_time_dagger_control
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      policy.time_input: true
      init_from: data/experiments/tiny_film_multi300_time/tiny_tokens_film/checkpoints/018000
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
