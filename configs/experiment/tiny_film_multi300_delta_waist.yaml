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
# Measured (session 24, 2-core machine): `vla train <the train stage's overrides> stop_after=9000`,
# 9,000 updates in 33.4 min (a test run shared the machine for 7 of them); validation target error 2.32 cm.
# Held-out action error at update 9,000 (scripts/probe_action_error.py as in tiny_film_multi300_delta):
#   0.0151 rad (delta: 0.0134; tiny_film_multi300_2core: 0.0238), waist 0.0454 (0.0256; 0.0636), right
#   arm 0.0325 (0.0335; 0.0600); slots more than twice as wrong as holding still 4/230 (0/230; 36/230).
# Beside the expert (scripts/probe_drift.py --episodes 5, ensemble m=0.1): |state - expert| at steps
#   30/60/120/240 0.090/0.097/0.228/0.166 rad (delta at 18,000: 0.075/0.111/0.323/0.386; absolute at
#   18,000: 0.090/0.117/0.181/0.121); the waist ends at its limit in 0 of 5 episodes (delta: 2 of 5).
# Closed loop, ensemble m=0.1, test seeds 100000..100149 (30 per task), greedy:
#   1/150 (CI 0.1-3.7%; box 1; no_grasp 112, knocked_over 29, stopped_short 5, timeout 3; touched 76)
#   against tiny_film_multi300_2core's 009000: 3/150 (CI 0.7-5.7%; cup 2, bottle 1; touched 72). At half
#   its updates the absolute recipe is near zero too, so this does not decide; the remaining 9,000
#   updates (the pipeline resumes the run) and the planned evals below are the next step.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_delta_waist/tiny_tokens_film/checkpoints/009000
#     task=all condition=nominal episodes=150 seed=100000 workers=1 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_delta_waist/eval/nominal_ensemble0.1_009000_150
#   (and checkpoint=data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/009000,
#    out=data/experiments/tiny_film_multi300_2core/eval/nominal_ensemble0.1_009000_150, at the same time)
# Session 25: the remaining 9,000 updates (`vla pipeline experiment=tiny_film_multi300_delta_waist
# only=[train]` resumed the run), 31.2 min (64.6 min of training in all); validation CE 1.385, target error
# 2.12 cm. Closed loop with the ensemble on the same 150 test episodes, nothing else running:
#   0/150 (CI 0.0-2.5%; no_grasp 123, knocked_over 22, stopped_short 4, timeout 1; touched 53, grasped 3)
#   against tiny_film_multi300_2core's 018000 on the same episodes (the first 150 of its 500-episode
#   eval): 19/150 (touched 95, grasped 27). Keeping the waist absolute does not rescue delta tokens; the
#   500-episode evals below were not run.
#   vla eval checkpoint=data/experiments/tiny_film_multi300_delta_waist/tiny_tokens_film task=all
#     condition=nominal episodes=150 seed=100000 workers=2 sim.image_size=64 executor=ensemble
#     executor.m=0.1 out=data/experiments/tiny_film_multi300_delta_waist/eval/nominal_ensemble0.1_150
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
