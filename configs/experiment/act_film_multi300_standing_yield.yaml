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
# Measured (session 38, 2-core AMD EPYC; a fresh-clone `make test` shared the CPU with the first collect, and a
# one-episode probe with the first 2 minutes of training):
#   collect 1,148 s and 664 s: the standing expert with the yield kept 407/500 and 408/500, 815 in all (without
#   it: 818); it fell in 7 of the 1,000 episodes (bottle 3, move cup 3, move box 1) against 46 without it.
#   convert 1,340 s (815 episodes, 253,780 frames). Train 62.4 min (3,742 s, 10,000 updates, 2.7 updates/s,
#   176 samples/s; session 36's standing run on this machine took 53.6 min) + 108 s of set-up, 765 train / 50
#   validation episodes; validation L1 0.0351, target error 2.68 cm (without the yield: 0.0325, 2.55 cm, on
#   its own validation episodes), KL 3e-6. Through the balance layer with the yield, 3.95 and 4.07 ms p50 per
#   call, 390-396 calls per episode:
#   the first 150: 56/150 (37.3%, CI 30.0-45.3%; cup 16, box 15, bottle 2, move cup 15, move box 8) against
#     47/150 for the policy trained without the yield (by seed 23 won, 14 lost) and the fixed pelvis's 78/150;
#     fell 1
#   the other 350: 140/350 (40.0%, CI 35.0-45.2%), fell 0
#   all 500: 196/500 (39.2%, CI 35.0-43.5%; cup 40, box 41, bottle 12, move cup 59, move box 44), fell 1/500
#     (0.2%). Against the policy trained without the yield, 170/500: by seed 80 won, 54 lost (McNemar chi2
#     4.7). knocked_over 161, no_grasp 115, stopped_short 21, dropped 4, timeout 2; touched 492, grasped 188
#     (fixed pelvis: 495, 308).
# Against the fixed pelvis's 280/500 (56.0%): 16.8 points below (z = 5.3; by seed 62 won, 146 lost), where
# issue 8 allows 15 (at least 205/500): the falls half holds (0.2%, at most 2% asked), the success half misses
# by 9 episodes. The gap is in the pick tasks (cup 40 against 62, box 41 against 75, bottle 12 against 42);
# the two move tasks are within 5 points (59 against 62, 44 against 39).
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
