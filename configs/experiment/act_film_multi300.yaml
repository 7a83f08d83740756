# @package _global_
# Issue 5 (and the ACT half of issue 8), the multi-task ACT with everything that made the tiny token policy
# succeed: act_cpu's ACT scored 0/100 multi-task on 55 clean demos per task, and act_aux_multi (DART + the
# auxiliary target loss) was never run. Here ACT gets the best tiny recipe's data and inputs at once:
# tiny_aux_multi300's 1,000 DART demos (941 kept), the frozen MiniLM encoder, the auxiliary target loss
# (ACT's keypoint head reads the instruction too), FiLM on its conv stages (policy.film, as
# tiny_film_multi300_2core's policy, 59/500 with the ensemble), and the temporal ensemble at eval.
#   vla pipeline experiment=tiny_aux_multi300 'only=[collect,convert]'   (the shared dataset)
#   vla pipeline experiment=act_film_multi300
# Planned in session 31 before it ran. The CPU ACT config (dim_model 256, small_cnn [32, 64, 128, 128])
# trains at 48 samples/s (one update of batch 32: 663 ms) against the tiny policy's 502 (batch 64: 127 ms),
# measured side by side on one thread beside a collect: 60 minutes would be under an epoch of these
# 285,860 frames. So this ACT is smaller where the time goes: the tiny policy's conv widths
# [16, 32, 64, 64] (4 x 4 tokens per camera at 64 x 64, as before), dim_model 128, 4 heads, feed-forward
# 512, 2 encoder layers, 1 decoder layer, the CVAE kept (latent 32, 2 encoder layers, KL weight 10):
# 1.36M parameters, 217 samples/s in the same measurement (295 ms per update of batch 64). Batch 64 and
# 9,000 updates (2 epochs), the number that fits the issue's 60 minutes on both cores if the training loop
# runs at 2.5 updates/s or faster; the rate of the first few hundred updates decides whether the plan is cut
# before the run goes on (as tiny_film_multi300_2core's was). The first start went at 4.66 updates/s (1,080
# updates in 232 s after the frame cache, 330 samples/s), nearly twice that, so it was stopped there and
# the plan raised to 14,000 updates (50 min at that rate, 58 at 4.0; 3.1 epochs) before it ran again,
# checkpoints and validation every 3,500. Eval: the temporal ensemble (m = 0.1) on the
# first 150 test episodes (seeds 100000.., 30 per task; tiny_film_multi300_2core: 19/150 there), then the
# other 350 if the session has the time.
# Measured (session 31, 2-core AMD EPYC, nothing else running during the training): train 51.9 min (3,116 s,
# 14,000 updates, 4.5 updates/s, 288 samples/s; the frame cache was built by the stopped first start), 891
# train / 50 validation episodes; validation L1 0.0095 (normalized actions), target error 2.13 cm
# (tiny_film_multi300_2core: 2.12), KL 1e-6 (the CVAE's latent carries next to nothing, as usual on
# scripted demonstrations). Temporal ensemble m=0.1, nominal, 3.4 ms p50 per call, 427 calls per episode:
#   the first 150: 12/150 (8.0%, CI 4.6-13.5%; cup 4, box 7, bottle 1) against the tiny policy's 19/150;
#     knocked_over 56, no_grasp 67, dropped 9; touched 124, grasped 24
#     vla eval checkpoint=data/experiments/act_film_multi300/act_film task=all condition=nominal episodes=150
#       seed=100000 workers=2 sim.image_size=64 executor=ensemble executor.m=0.1 video=true video_episodes=1
#       out=data/experiments/act_film_multi300/eval/nominal_ensemble0.1_150
#   the other 350: 39/350 (11.1%, CI 8.3-14.9%; cup 10, box 27, bottle 2)
#   all 500: 51/500 (10.2%, CI 7.8-13.2%; cup 14, box 34, bottle 3, move cup 0, move box 0) against the tiny
#     policy's 59/500 (11.8%, CI 9.3-14.9%) on the same seeds and act_cpu's 0/100; wrong_object 0;
#     no_grasp 212, knocked_over 205 (tiny: 318, 70), dropped 15, stopped_short 10, timeout 7, fell 0;
#     touched 421, grasped 77 (tiny: 92 grasped)
# Held-out paraphrases (instructions=heldout, the first 150, the ensemble; added after the plan, run after
# the nominal evals): 11/150 (7.3%, CI 4.1-12.7%; cup 2, box 5, bottle 3, move box 1), wrong_object 0,
# against 12/150 on the training wording (tiny_film_multi300_2core: 49/500 on all 500).
# The first multi-task ACT that succeeds: the DART data, the auxiliary target loss, FiLM and the ensemble
# take it from 0 to the tiny policy's level (the CIs overlap), with the same shape of failure (no grasp, or
# the object knocked over near the grasp) and no success on the two move tasks. Far from issue 5's 80%.
name: act_film_multi300
root: data/experiments/act_film_multi300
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
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/act_film
      steps: 14000
      batch_size: 64
      val_episodes: 50
      val_every: 3500
      save_every: 3500
      threads: 2
      seed: 0
  - eval:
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
  - eval:  # added after the plan
      checkpoint: ${root}/act_film
      task: all
      instructions: heldout
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1_150
