# @package _global_
# Issue 8, the policy half, on demonstrations collected with the balance layer's arm yield: session 37 turned
# the yield on in robot=g1_standing (arm_yield_margin 0.03 m) and measured it under a policy trained on
# demonstrations collected without it (act_film_multi300_standing_chunk50: 170/500, no falls, 22.0 points
# below the fixed pelvis's 280/500). The yield acts in 193 of the clean expert's 250 episodes, so those
# demonstrations differ from what the layer now gives. This experiment collects the standing dataset again
# with the yield on and trains the same recipe on it. The issue asks for success within 15 points of the
# fixed-pelvis policy (at least 205/500 against 280/500) and falls at most 2% (at most 10/500).
#   vla pipeline experiment=act_film_multi300_standing_yield
# Planned in session 38 before it ran: tiny_film_multi300_standing's two collects and its convert unchanged
# (1,000 DART demos from seeds 0..999: noise std 0.05, tau 0.3, in 75% of the episodes; 64 px; two workers)
# except the arm yield (g1_standing's default, 0.03 m, where that dataset pins 0.0), and
# act_film_multi300_standing_chunk50's train stage unchanged (ACT with FiLM, MiniLM, the auxiliary target
# loss, chunk_size 50; small_cnn [16, 32, 64, 64], dim_model 128, 4 heads, feed-forward 512, 2 encoder layers,
# 1 decoder layer, 2 CVAE encoder layers; batch 64, 10,000 updates, threads 2, seed 0). Eval: robot=g1_standing
# with the yield, the temporal ensemble (m = 0.1), nominal, the first 150 test episodes (seeds
# 100000..100149; the policy trained without the yield: 47/150) and then the other 350 (seeds
# 100150..100499; 123/350). One training seed on each side.
name: act_film_multi300_standing_yield
root: data/experiments/act_film_multi300_standing_yield
stages:
  - collect:
      robot: g1_standing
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
      robot: g1_standing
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
      repo_id: local/act_film_multi300_standing_yield
      seed: 0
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
      dataset: ${root}/lerobot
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
