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
