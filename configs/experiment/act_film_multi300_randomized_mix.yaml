# @package _global_
# Issue 5: domain randomization in the demonstrations. act_film_multi300_chunk50, the best multi-task ACT
# (280/500 nominal), scores 144/500 under `condition=randomized` (hues, light, camera offsets and +-15 cm
# positions its 941 nominal demos never show; knocked_over 180, no_grasp 151). Issue 5 asks 60% there. The
# field's answer is to randomize the training scenes (domain randomization, as in robosuite and LeRobot's
# sim benchmarks). This run is act_film_multi300_chunk50 with one change, the data: 500 more DART demos
# (100 per task) collected under `condition=randomized`, on seeds 1000..1499 (disjoint from the nominal
# demos' 0..999 and the test seeds from 100000), trained on beside the 941 nominal ones
# (`dataset=[...]`, one normalization over both). All else as chunk 50: k = 50, the same recipe, seed 0,
# 10,000 updates of batch 64 (so about 1.5 epochs in place of 2.2), the ensemble m = 0.1.
# After this run the `randomized` eval no longer measures generalization to scenes of a kind the policy
# never saw; it measures the policy on unseen layouts, hues and lights drawn from the distribution it was
# trained on. The notes report it as that. The nominal and held-out paraphrase evals keep their meaning.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'   (the nominal dataset)
#   vla pipeline experiment=act_film_multi300_randomized_mix
# Planned in session 40 before it ran.
# Measured (session 40, 2-core AMD EPYC, nothing else running): collect 8.4 min (the expert kept 468 of
# 500 under the randomized condition and the DART noise: cup 98, box 100, bottle 75, move cup 100, move box
# 95); convert 13.3 min (142,032 frames); train 56.4 min (3,384 s, 10,000 updates, 2.9-3.2 updates/s) plus
# 55 s of set-up, within issue 5's 60 minutes, on 1,359 training episodes (412,178 frames). Validation (50
# episodes of both datasets, so not comparable with chunk 50's): L1 0.0221, target error 2.68 cm. Greedy,
# the ensemble m=0.1, the 500 test seeds from 100000, 100 per task; 4.1-4.3 ms p50 per call:
#   nominal: 313/500 (62.6%, CI 58.3-66.7%; cup 66, box 89, bottle 41, move cup 65, move box 52) against
#     chunk 50's 280/500 (by seed 93 won, 60 lost; McNemar chi2 6.7); knocked_over 116, no_grasp 30,
#     stopped_short 21, dropped 19, timeout 1, wrong_object 0; grasped 351 (chunk 50: 308); issue 5 asks 80%
#   randomized (layouts, hues and lights drawn from the distribution of the new demos, on unseen seeds):
#     232/500 (46.4%, CI 42.1-50.8%; cup 53, box 62, bottle 17, move cup 67, move box 33) against 144/500
#     (131 won, 43 lost; chi2 43.5); knocked_over 154, no_grasp 84, wrong_object 1 (0.2%); issue 5 asks 60%
#   held-out paraphrases (instructions=heldout, never in training): 306/500 (61.2%, CI 56.9-65.4%; cup 70,
#     box 89, bottle 34, move cup 63, move box 50) against chunk 50's 245/500 (102 won, 41 lost; chi2 25.2)
#     and this policy's 313/500 on the training wording (36 won, 43 lost; chi2 0.5); wrong_object 0; issue 5
#     asks 50%: met
name: act_film_multi300_randomized_mix
root: data/experiments/act_film_multi300_randomized_mix
stages:
  - collect:
      task: all
      condition: randomized
      episodes: 500
      seed: 1000
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_r
  - convert:
      raw:
        - ${root}/episodes_r
      out: ${root}/lerobot
      repo_id: local/act_film_multi300_randomized_mix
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
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - ${root}/lerobot
      out: ${root}/act_film
      steps: 10000
      batch_size: 64
      val_episodes: 50
      val_every: 2500
      save_every: 2500
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/act_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal_ensemble0.1
  - eval:
      checkpoint: ${root}/act_film
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/randomized_ensemble0.1
  - eval:
      checkpoint: ${root}/act_film
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1
