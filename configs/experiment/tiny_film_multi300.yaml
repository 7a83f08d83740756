# @package _global_
# Issue 5 on CPU, multi-task: tiny_aux_multi300 with the instruction conditioning the image encoder. In
# tiny_aux_multi the policy reached the named object but did not grasp it, and its keypoints placed the
# target to 2.6 cm against 1.1 cm for the single-task policy: its keypoints must follow every object, and
# only the trunk knows which one is meant. With policy.film=true the instruction embedding modulates every
# conv stage (FiLM, as RT-1 and BC-Z), and with aux_language=false the auxiliary loss asks the keypoints
# themselves to place the named object, as the single-task policy's do for its cup.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300
# Everything else as tiny_aux_multi300: the same 1,000-episode dataset, tiny, head=tokens, frozen MiniLM,
# aux_target_weight 1.0, batch 64, the same number of updates, seed 0; eval on the test seeds from 100000.
# Planned in session 21 before it ran; trained side by side with tiny_aux_multi300's policy, one core
# each (threads=1), so that the two are measured on the same machine in the same hour.
# Measured (session 21, 2-core machine): train 62.4 min on one core beside the plain run (3.7 updates/s: the
# FiLM passes cost about 15%; 2.4 min over the issue's 60); validation CE 1.074, target error 2.23 cm from the
# keypoints alone (the plain run's keypoints with the instruction: 2.66 cm). Greedy, test seeds 100000..,
# 100 per task:
#   20/500 (CI 2.6-6.1%) against the plain run's 2/500 (CI 0.1-1.4%): cup 1, box 7, bottle 1, move cup 4,
#   move box 7; knocked_over 252, no_grasp 188, stopped_short 28, dropped 10, timeout 2, wrong_object 0
#   vla eval checkpoint=data/experiments/tiny_film_multi300/tiny_tokens_film task=all condition=nominal
#     episodes=500 seed=100000 workers=2 sim.image_size=64 video=true video_episodes=1
#     out=data/experiments/tiny_film_multi300/eval/nominal
# FiLM is the first change that moves the multi-task policy (10x, the CIs apart), but 4% is far from the
# issue's 60%. On held-out paraphrases (instructions=heldout, the same 500 seeds, workers=2): 17/500 (CI
# 2.1-5.4%; cup 3, box 6, bottle 1, move cup 4, move box 3; wrong_object 0), as on the training wording.
name: tiny_film_multi300
root: data/experiments/tiny_film_multi300
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/tiny_tokens_film
      steps: 14000
      batch_size: 64
      val_episodes: 50
      val_every: 3500
      save_every: 3500
      threads: 1
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_film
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
      checkpoint: ${root}/tiny_tokens_film
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/heldout_paraphrases
