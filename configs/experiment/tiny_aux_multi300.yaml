# @package _global_
# Issue 5 on CPU, multi-task, with more data per task: tiny_aux_multi (120 DART demos per task, 7/500)
# changed in the amount of data. Planned (session 21, before it ran) with 300 demos per task as
# tiny_aux_cup had, 1,500 episodes in three collects; cut to two collects, 1,000 episodes (200 per task),
# before convert and training ran, because the third collect and its convert (about 30 min) would not
# have left the session time for a 60-minute training and the evals. The name keeps the plan's.
#   vla pipeline experiment=tiny_aux_multi300        (about 2 h on 2 cores; reruns reuse finished stages)
# Collect: task=all, 1,000 episodes in two runs of 500 (seeds 0..499 and 500..999; episode i of a run does
# task i mod 5, so 100 per task per run), DART noise as in tiny_aux_multi (3 in 4 episodes perturbed, std
# 0.05 rad, tau 0.3 s). Convert writes aux.target_xy. Train: tiny, head=tokens, frozen MiniLM,
# aux_target_weight 1.0, aux_language=true, batch 64 as tiny_aux_multi, seed 0; trained side by side with
# tiny_film_multi300's FiLM policy, one core each (threads=1), with the number of updates both fit in the
# issue's 60 minutes so run (set from their measured rate before the runs). Eval: 100 episodes per task on
# the test seeds from 100000, disjoint from training.
# Measured (session 21, 2-core machine): collect 1,000 episodes in 26 min (the expert kept 941: bottle 144/200
# under the DART noise, the other tasks 199-200/200); convert 47.6 min (285,860 frames; 11 of it the reload
# check, and a test suite shared the CPU for 10 min); train 53.3 min on one core beside the FiLM run (2.7 min
# building the frame cache, 4.4 updates/s; validation CE 1.064, target error 2.66 cm). Greedy, test seeds
# 100000.., 100 per task:
#   2/500 (CI 0.1-1.4%): cup 0, box 2, bottle 0, move cup 0, move box 0;
#   knocked_over 335, no_grasp 143, stopped_short 15, dropped 4, timeout 1, wrong_object 0
#   vla eval checkpoint=data/experiments/tiny_aux_multi300/tiny_tokens_aux task=all condition=nominal
#     episodes=500 seed=100000 workers=1 sim.image_size=64 video=true video_episodes=1
#     out=data/experiments/tiny_aux_multi300/eval/nominal
# 200 demos per task (against 120) and 14,000 updates do not change the outcome (tiny_aux_multi: 3/500 at
# 16,000). The heldout-paraphrase eval was not run.
name: tiny_aux_multi300
root: data/experiments/tiny_aux_multi300
stages:
  - collect:
      task: all
      episodes: 500
      seed: 0
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_a
  - collect:
      task: all
      episodes: 500
      seed: 500
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_b
  - convert:
      raw:
        - ${root}/episodes_a
        - ${root}/episodes_b
      out: ${root}/lerobot
      repo_id: local/tiny_aux_multi300
      seed: 0
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: true
      dataset: ${root}/lerobot
      out: ${root}/tiny_tokens_aux
      steps: 14000
      batch_size: 64
      val_episodes: 50
      val_every: 3500
      save_every: 3500
      threads: 1
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_aux
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal
  - eval:
      checkpoint: ${root}/tiny_tokens_aux
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/heldout_paraphrases
