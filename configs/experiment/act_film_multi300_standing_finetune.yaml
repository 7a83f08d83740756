# @package _global_
# Issue 8, the policy half, with the fixed pelvis's policy as the starting point. act_film_multi300_standing_yield
# (session 38) trained the chunk-50 ACT recipe from a fresh init on the 815 standing demonstrations collected
# with the arm yield: 196/500 through the balance layer with 1 fall, 16.8 points below the fixed pelvis's
# 280/500 (act_film_multi300_chunk50), where the issue allows 15 (at least 205/500). The gap is in the pick
# tasks (cup 40 against 62, box 41 against 75, bottle 12 against 42; grasped 188 against 308), and the two
# move tasks are within 5 points. The fixed-pelvis policy has learned those grasps from 941 demonstrations of
# the same action space (the 31 upper-body targets) and the same scenes; standing changes the dynamics below
# the targets (the pelvis sways 5-7 cm as the arms reach) and the view from the torso camera. This experiment
# fine-tunes that policy on the standing demonstrations (`init_from`, which keeps its normalization) in
# place of the fresh init, all else as act_film_multi300_standing_yield's train stage, one variable changed.
#   vla pipeline experiment=act_film_multi300_standing_finetune
# Planned in session 39 before it ran: init_from act_film_multi300_chunk50's update-10,000 checkpoint
# (trained 50.4 min on tiny_aux_multi300's 941 fixed-pelvis demos); dataset act_film_multi300_standing_yield's
# LeRobot dataset (815 standing demos with the yield; the same 50 validation episodes, seed 0); ACT with FiLM,
# MiniLM, the auxiliary target loss, chunk_size 50, the same architecture; batch 64, 10,000 updates (the
# optimizer, warm-up and cosine schedule start afresh), threads 2, seed 0. Eval: robot=g1_standing with the
# yield, the temporal ensemble (m = 0.1), nominal, the first 150 test episodes (seeds 100000..100149; the
# fresh init: 56/150) and then the other 350 (seeds 100150..100499; 140/350). One training seed. The training
# compute is the two runs together (about 1.9 hours on this CPU), which issue 8 does not bound (issue 5's
# 60-minute bound is for its own policy).
# Measured (session 39, 2-core AMD EPYC, nothing else running during training):
#   train 58.0 min (3,482 s, 10,000 updates, 2.87 updates/s, 185 samples/s) + 10 s of set-up; validation L1
#   0.0311 and target error 2.38 cm at 10,000 (the fresh init: 0.0351, 2.68 cm on the same 50 episodes; at
#   2,500 updates 0.0357, 2.65 cm, where the fresh init had 0.0438, 3.23 cm). Through the balance layer with
#   the yield, 3.49 and 3.52 ms p50 per call, 351-354 calls per episode:
#   the first 150: 96/150 (64.0%, CI 56.1-71.2%; cup 20, box 20, bottle 12, move cup 26, move box 18) against
#     56/150 for the fresh init and the fixed pelvis's 78/150; fell 1
#   the other 350: 225/350 (64.3%, CI 59.1-69.1%), fell 0
#   all 500: 321/500 (64.2%, CI 59.9-68.3%; cup 74, box 74, bottle 41, move cup 86, move box 46), fell 1/500
#     (0.2%). knocked_over 84, no_grasp 75, dropped 14, stopped_short 5; touched 493, grasped 324. Against
#     the fresh init's 196/500: by seed 172 won, 47 lost (McNemar chi2 70.2).
# Against the fixed pelvis's 280/500 (56.0%): 8.2 points above (by seed 96 won, 55 lost; McNemar chi2 10.6),
# where issue 8 asks at most 15 below; falls 0.2% (at most 2% asked). Both halves of issue 8's policy target
# hold. The standing policy has had the fixed pelvis's 10,000 updates and 941 demos before its own 10,000 on
# the 815 standing demos, so being above the fixed pelvis says that start is worth more than the standing
# dynamics cost; the fixed pelvis given the same extra 10,000 updates on its own data is not measured.
name: act_film_multi300_standing_finetune
root: data/experiments/act_film_multi300_standing_finetune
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
      init_from: data/experiments/act_film_multi300_chunk50/act_film/checkpoints/010000
      dataset: data/experiments/act_film_multi300_standing_yield/lerobot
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
