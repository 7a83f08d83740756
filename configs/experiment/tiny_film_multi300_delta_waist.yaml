# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300_delta (delta action tokens) with the waist's three joints
# kept absolute (policy.absolute_dofs=[0, 1, 2]). Delta tokens halved the held-out action error (0.0125
# against 0.0218 rad; waist 0.0244 against 0.0594) but scored 6/500 with the ensemble against 59/500:
# rolled out beside the expert on the same test seeds, the delta policy follows it as closely as the
# absolute one for the first 60 steps, then drifts, its waist running to the joint limits (roll and pitch
# -0.52 rad), since nothing anchors a joint that each chunk moves relative to where the last one left it.
# The waist is the joint that drifts; the arm and hand act on the object in view.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_delta_waist
# Everything as tiny_film_multi300_delta except policy.absolute_dofs=[0, 1, 2]. Planned in session 24,
# before it ran; that session had time for the first 9,000 of the 18,000 updates (`vla train ...
# stop_after=9000`: the same schedule, so its 009000 checkpoint compares with tiny_film_multi300_2core's
# and tiny_film_multi300_delta's 009000), evaluated with the ensemble on 50 episodes per task beside
# tiny_film_multi300_2core's 009000 on the same seeds.
name: tiny_film_multi300_delta_waist
root: data/experiments/tiny_film_multi300_delta_waist
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.action_frame: delta
      policy.absolute_dofs: [0, 1, 2]
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/tiny_tokens_film
      steps: 18000
      batch_size: 64
      val_episodes: 50
      val_every: 4500
      save_every: 4500
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_film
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
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1
