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
