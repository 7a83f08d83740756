# @package _global_
# Issue 8, the policy half, with the fixed-pelvis recipe that issue 5 now stands on: act_film_multi300_chunk50
# (the multi-task ACT with chunks of 50 actions, 280/500 nominal on the fixed pelvis with the ensemble)
# trained on standing demonstrations and evaluated through the whole-body balance layer (robot=g1_standing:
# pelvis free, legs actuated, vla.sim.balance under the policy's 31 upper-body targets). The issue asks for
# its success within 15 points of the fixed-pelvis policy (at least 205/500 against 280/500) and falls at
# most 2% (at most 10/500).
#   vla pipeline experiment=tiny_film_multi300_standing 'only=[collect,convert]'   (the standing dataset)
#   vla pipeline experiment=act_film_multi300_standing_chunk50
# Planned in session 36 before it ran: act_film_multi300_chunk50's train stage unchanged (ACT with FiLM,
# MiniLM, the auxiliary target loss, chunk_size 50; small_cnn [16, 32, 64, 64], dim_model 128, 4 heads,
# feed-forward 512, 2 encoder layers, 1 decoder layer, 2 CVAE encoder layers; batch 64, 10,000 updates,
# threads 2, seed 0) except the dataset: tiny_film_multi300_standing's 818 standing DART demos from the same
# collect seeds 0..999 (255,283 frames; fixed pelvis: 941 demos, 285,860 frames). Session 32's standing ACT
# (act_film_multi300_standing, chunk 10) differs from this run in the chunk and its schedule (14,000 updates).
# Eval: robot=g1_standing, the temporal ensemble (m = 0.1), nominal, the first 150 test episodes (seeds
# 100000..100149, 30 per task; fixed-pelvis chunk 50: 78/150) and then the other 350 (seeds
# 100150..100499; fixed pelvis: 202/350, 280/500 on all 500). One training seed on each side.
# Measured (session 36, 2-core AMD EPYC, nothing else running): the standing dataset rebuilt by its pipeline
#   line above (collects 616 s and 630 s, convert 1,369 s; the same 818 episodes and 255,283 frames as
#   sessions 29 and 32). Train 53.6 min (3,219 s, 10,000 updates, 3.1 updates/s, 205 samples/s) + 95 s of
#   set-up, 768 train / 50 validation episodes; validation L1 0.0325 (fixed pelvis: 0.0189), target error
#   2.55 cm (2.26), KL 4e-6. Through the balance layer, the temporal ensemble m=0.1, nominal, 3.2 and 3.4 ms
#   p50 per call (the two runs), 390-392 calls per episode:
#   the first 150: 34/150 (22.7%, CI 16.7-30.0%; cup 12, box 7, bottle 0, move cup 8, move box 7) against
#     the fixed-pelvis chunk-50 ACT's 78/150; fell 17 (14 of them bottle)
#   the other 350: 110/350 (31.4%, CI 26.8-36.5%), fell 23
#   all 500: 144/500 (28.8%, CI 25.0-32.9%; cup 40, box 31, bottle 8, move cup 36, move box 29) against the
#     fixed pelvis's 280/500 (56.0%): 27.2 points below (two-proportion z = 8.7). Fell 40/500 (8.0%): bottle
#     34, move cup 5, cup 1; all 34 bottle falls at control steps 198-223, where the standing expert's own
#     DART-noised bottle demos fell (12 of their 16 falls at steps 184-224). knocked_over 188, no_grasp 109,
#     stopped_short 14, dropped 3, timeout 2; touched 487, grasped 130 (fixed pelvis: 495, 308).
# Neither of issue 8's numbers holds for this recipe: 27.2 points below (the issue allows 15) and falls 8.0%
# (it allows 2%). Against session 32's chunk-10 standing ACT (25/500, fell 4/500) the chunk of 50 lifts the
# standing success by the same factor as the fixed pelvis's (25 to 144, 5.8x; 51 to 280, 5.5x), so the gap in
# points grows from 5 to 27, and the policy falls ten times as often, nearly all in the bottle's reach.
# Added after the plan, the first 150, the ensemble m=0.1:
#   the balance layer's ankle strategy (robot.ankle_feedback=[1.5, 0.1], which cut the noised expert's falls
#     from 27/300 to 8/300 in session 30): 31/150 (20.7%, CI 15.0-27.8%), fell 14 (all bottle, steps
#     198-224) against 34/150 and 17 without it: no fix for these falls.
# Added in session 37, after the plan: the balance layer's arm yield (robot.arm_yield_margin=0.03, now
#   g1_standing's default; the stages above pin it off as they ran). In the two falls traced (seeds 100002
#   and 100007) a wrist or thumb pressed 40-50 N on the knocked-over bottle for about a second until the
#   robot tipped back over its heels; the yield stops an arm that touches something from pressing while
#   the feet's centre of pressure is within 3 cm of the support polygon's edge. The same checkpoint, seeds
#   and executor:
#   the first 150: 47/150 (31.3%, CI 24.5-39.1%; cup 16, box 9, bottle 4, move cup 10, move box 8), fell 0
#     (0.02 m, run outside this file to pick the margin: 45/150, fell 1)
#   the other 350: 123/350 (35.1%, CI 30.3-40.3%), fell 0
#   all 500: 170/500 (34.0%, CI 30.0-38.3%; cup 45, box 35, bottle 16, move cup 49, move box 25), fell 0/500
#     against 144/500 and 40 falls without it (paired by seed: 53 episodes won, 27 lost; McNemar chi2 7.8);
#     the 17 falls of the first 150 became 12 knocked_over, 3 no_grasp, 2 successes. knocked_over 174,
#     no_grasp 125, stopped_short 17, dropped 8, timeout 6; touched 486, grasped 165. The yield acted in 479
#     of the 500 episodes. 4.0-4.1 ms p50 per call, 402-403 calls per episode.
#   Against the fixed pelvis's 280/500: 22.0 points below (z = 7.0). The falls half of issue 8 holds (0/500,
#   at most 2% asked); the success half does not (the issue allows 15 points). The policy was trained on
#   demonstrations collected without the yield, which acts in 193 of the clean expert's 250 episodes.
name: act_film_multi300_standing_chunk50
root: data/experiments/act_film_multi300_standing_chunk50
stages:
  - train:
      policy: act
      chunk_size: 50
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.film: true
      policy.small_cnn_channels: [16, 32, 64, 64]
      policy.dim_model: 128
      policy.n_heads: 4
      policy.dim_feedforward: 512
      policy.n_encoder_layers: 2
      policy.n_decoder_layers: 1
      policy.n_vae_encoder_layers: 2
      dataset: data/experiments/tiny_film_multi300_standing/lerobot
      out: ${root}/act_film
      steps: 10000
      batch_size: 64
      val_episodes: 50
      val_every: 2500
      save_every: 2500
      threads: 2
      seed: 0
  - eval:
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.1_150
  - eval:
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 350
      seed: 100150
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_350
  - eval:  # added after the plan: the balance layer's ankle strategy (robot.ankle_feedback) under the same policy
      robot: g1_standing
      robot.arm_yield_margin: 0.0  # as measured: the balance layer before its arm yield (session 37)
      robot.ankle_feedback: [1.5, 0.1]
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ankle_ensemble0.1_150
  - eval:  # added after the plan (session 37): the balance layer's arm yield (robot.arm_yield_margin) under the same policy
      robot: g1_standing
      robot.arm_yield_margin: 0.03
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_yield0.03_ensemble0.1_150
  - eval:  # added after the plan (session 37): the arm yield on the other 350
      robot: g1_standing
      robot.arm_yield_margin: 0.03
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 350
      seed: 100150
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_yield0.03_ensemble0.1_350
