# @package _global_
# Issue 5 on CPU, multi-task: fine-tune tiny_film_multi300_time's 18,000-update checkpoint (the episode
# time as an input, seed 0) on the aggregate of the expert demonstrations and session 25's DAgger round
# (tiny_film_multi300_dagger_agg's lerobot_dagger: 437 episodes driven by tiny_film_multi300_2core up to
# a handover in [1, 6] s, labelled by the expert at every step; aux.driven), training only chunk step 0 of
# the driven frames.
# A DAgger label is the expert's IK step from the state the policy reached toward its plan's pose at the
# plan clock (the episode time, held back while a grasp waits), so where the policy stalled the labels
# move on with the clock while the images and joint positions do not: a policy without the
# time cannot fit them, which may be why that round did not help (14/150 against its control's 20/150).
# Its control is tiny_film_multi300_time_dagger_control (the same fine-tune on the expert data alone).
#   vla pipeline experiment=tiny_film_multi300_time_dagger_agg
# Fine-tune as tiny_film_multi300_dagger_agg and _control: 6,000 updates at lr 1e-4 (100 warm-up, cosine),
# batch 64, seed 0, threads=2; the policy config of tiny_film_multi300_time. Eval: greedy with the temporal
# ensemble (m=0.1), the first 150 test episodes from seed 100000.
# Planned in session 27, before it ran and after tiny_film_multi300_time scored 6/150 on these episodes
# (tiny_film_multi300_2core, without the time, 19/150): the question is whether DAgger helps a policy
# that can represent its labels, against the same fine-tune without them.
# Measured (session 27, 2-core machine): fine-tune 6,000 updates in 13.7 min on 1,328 training episodes
#   (401,292 frames); validation (50 episodes of both datasets) CE 0.950, target error 2.03 cm.
#   Closed loop, ensemble m=0.1, the first 150 test episodes: 7/150 (4.7%, CI 2.3-9.3%; cup 2, box 5, the
#   other three tasks 0); knocked_over 44, no_grasp 80, stopped_short 14, dropped 3, timeout 2; the target
#   was touched in 124 episodes and grasped in 16. 455 policy calls per episode, 2.5 ms p50; 4.8 min.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_time_dagger_agg/tiny_tokens_film task=all
#     condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_time_dagger_agg/eval/nominal_ensemble0.1_150
#   Its control (tiny_film_multi300_time_dagger_control) 10/150 (touched 133, grasped 25), the start 6/150
#   (131, 14). As without the time (14/150 against the control's 20/150), the DAgger round does not beat
#   the same fine-tune on the expert data alone: the time-indexed labels are not why DAgger does not help.
name: tiny_film_multi300_time_dagger_agg
root: data/experiments/tiny_film_multi300_time_dagger_agg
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
      driven_chunk: first
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/tiny_film_multi300_dagger_agg/lerobot_dagger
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
