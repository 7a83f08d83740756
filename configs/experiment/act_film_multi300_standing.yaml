# @package _global_
# Issue 8, the policy half, with ACT: act_film_multi300's multi-task ACT (51/500 on the fixed pelvis with the
# ensemble) trained on standing demonstrations and evaluated through the whole-body balance layer
# (robot=g1_standing: pelvis free, legs actuated, vla.sim.balance under the policy's 31 upper-body targets).
# The issue asks for it within 15 points of the fixed-pelvis policy and falls at most 2%.
#   vla pipeline experiment=tiny_film_multi300_standing 'only=[collect,convert]'   (the standing dataset)
#   vla pipeline experiment=act_film_multi300_standing
# Planned in session 32 before it ran: act_film_multi300's train stage unchanged (ACT with FiLM, MiniLM, the
# auxiliary target loss; small_cnn [16, 32, 64, 64], dim_model 128, 4 heads, feed-forward 512, 2 encoder
# layers, 1 decoder layer, 2 CVAE encoder layers, 1.36M parameters; batch 64, 14,000 updates, threads 2,
# seed 0) except the dataset: tiny_film_multi300_standing's 818 standing DART demos from the same collect
# seeds 0..999 (255,283 frames; fixed pelvis: 941 demos, 285,860 frames). Eval: robot=g1_standing, the
# temporal ensemble (m = 0.1), nominal, the first 150 test episodes (seeds 100000..100149, 30 per task;
# fixed-pelvis ACT: 12/150) and then the other 350 (seeds 100150..100499; fixed-pelvis ACT: 51/500 on all
# 500). One training seed, so the comparison is read against the fixed-pelvis recipes' seed spread (the
# tiny recipe: 19, 4 and 8 of the first 150 with seeds 0, 1 and 2).
# Measured (session 32, 2-core AMD EPYC, nothing else running during the training): the standing dataset
#   rebuilt by its pipeline line above, 572 + 544 + 1,124 s, the same 818 episodes and 255,283 frames as
#   session 29's. Train 49.4 min (2,965 s, 14,000 updates, 4.7 updates/s, 311 samples/s) + 81 s of set-up,
#   768 train / 50 validation episodes; validation L1 0.0137 (fixed pelvis: 0.0095), target error 2.46 cm
#   (2.13), KL 4e-7. Through the balance layer, the temporal ensemble m=0.1, nominal, 3.1 ms p50 per call,
#   432 calls per episode:
#   the first 150: 6/150 (4.0%, CI 1.8-8.5%; cup 5, box 1) against the fixed-pelvis ACT's 12/150; fell 2;
#     no_grasp 80, knocked_over 54, stopped_short 4, dropped 3, wrong_object 1; touched 122, grasped 12 (24)
#   the other 350: 19/350 (5.4%, CI 3.5-8.3%; cup 11, box 8), fell 2
#   all 500: 25/500 (5.0%, CI 3.4-7.3%; cup 16, box 9, bottle 0, move cup 0, move box 0) against the
#     fixed-pelvis ACT's 51/500 (10.2%, CI 7.8-13.2%): 5.2 points below. Fell 4/500 (0.8%, CI 0.3-2.0%;
#     fixed pelvis 0); wrong_object 2; no_grasp 225, knocked_over 215 (fixed pelvis: 212, 205), stopped_short
#     21, dropped 8; touched 422, grasped 37 (fixed pelvis: 421, 77). The tiny recipe standing: 14/500.
# Both of the issue's numbers hold for ACT (5.2 points below, falls 0.8%), but the margin holds only because
# the fixed-pelvis policy is weak: standing halves its success (two-proportion z = 3.1), and grasps half as
# often while it touches as often. Its offline fit is worse too (validation target error 2.46 against
# 2.13 cm, trained on 13% fewer demos), so not all of the loss comes in closed loop.
name: act_film_multi300_standing
root: data/experiments/act_film_multi300_standing
stages:
  - train:
      policy: act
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
      steps: 14000
      batch_size: 64
      val_episodes: 50
      val_every: 3500
      save_every: 3500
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
      out: ${root}/eval/nominal_ensemble0.1_150to500
