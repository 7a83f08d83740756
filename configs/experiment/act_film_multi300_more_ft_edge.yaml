# @package _global_
# Issue 5's 60% randomized, from the best policy so far. act_film_multi300_more (47.7 min of training:
# 2,849 s + 12 s of set-up) holds 414/500 nominal, 389/500 held-out paraphrases and 276/500 randomized; its
# randomized failures follow the target's offset from its nominal spot (0.79, 0.64, 0.47, 0.30 by quarter,
# scripts/eval_factors.py). act_film_multi300_edge trained a fresh init on its five datasets plus 1,126 demos
# in the far band (every object 10-15 cm out, condition randomized_edge): the band rose (89/214 against 72)
# and everything else fell (215/500 randomized, 253/500 nominal). This run spends the 12 minutes that
# act_film_multi300_more leaves of issue 5's hour on fine-tuning it (`init_from`, which keeps its
# normalization) on the same six datasets, so the band demos arrive after the inner-square skill is learned
# and at a learning rate a third of the first run's.
#   vla pipeline experiment=act_film_multi300_more_ft_edge
# (needs the six datasets and act_film_multi300_more's final checkpoint: act_film_multi300_edge's header
# lists the commands that rebuild them.)
# Planned in session 52 before it ran: init_from act_film_multi300_more/act_film/checkpoints/015000 (its
# result); the six datasets of act_film_multi300_edge (4,176 demos, 1,253,601 frames; the band demos are 27%
# of the frames; 50 validation episodes, seed 0, drawn afresh from the six); the same model and recipe
# (ACT, FiLM, MiniLM, the auxiliary target loss, chunk 50, no CVAE, batch 64, threads 2, num_workers 1, seed
# 0); 3,000 updates (about 0.16 epochs) with lr 1e-4 (warm-up 100, cosine to 1e-5; the optimizer starts
# afresh). Time rule, set before the run: the policy's training is act_film_multi300_more's 2,861 s plus
# this run's; if that exceeds 3,600 s the result is reported and does not count for issue 5. Rate rule:
# if update 510 is reached after more than 125 s (0.245 s per update), the run is stopped, deleted and its
# steps cut to fit 700 s at that rate, committed before the restart. Selection: the final checkpoint is the
# result. Eval as act_film_multi300_more: greedy, the ensemble m = 0.1, the 500 test seeds from 100000,
# randomized first, then nominal, then held-out paraphrases.
# Measured (session 52, 2-core AMD EPYC, nothing else running during training): train 9.8 min (586 s, 3,000
# updates, 0.195 s each; update 510 at 103 s, so the rate rule did not fire) plus 16 s of set-up; with
# act_film_multi300_more's 2,861 s the policy's training is 3,463 s (57.7 min), within issue 5's hour.
# Validation (50 episodes of the six datasets) L1 0.0213 and 0.0198 at 1,500 and 3,000 (target error 2.41
# cm). Greedy, the ensemble m = 0.1, the final checkpoint, the test seeds from 100000, paired by seed:
#   randomized: 293/500 (58.6%, CI 54.2-62.8%; cup 58, box 77, bottle 34, move cup 72, move box 52) against
#     act_film_multi300_more's 276 (by seed this run won 68, lost 51; McNemar chi2 2.2) and
#     act_film_multi300_edge's 215 (126 won, 48 lost; chi2 34.1); the band (target offset at least 10 cm)
#     109/214 against 72, the inner square 184/286 against 204; knocked_over 122 (the bottle 61), no_grasp
#     53, stopped_short 16, dropped 15, timeout 1, wrong_object 0; 2.49 ms p50, 3.64 ms p95 per call.
#   nominal: 335/500 (67.0%, CI 62.8-71.0%; cup 71, box 86, bottle 54, move cup 76, move box 48) against
#     414 (14 won, 93 lost; chi2 56.9); knocked_over 108 against 45, no_grasp 30, dropped 16, stopped_short
#     7, timeout 4, wrong_object 0; 3.89 ms p50 (the next experiment's collect shared the CPU).
#   held-out paraphrases: not run. The eval was stopped at its start: with 293/500 randomized and 335/500
#     nominal this policy meets neither target, and its CPU time went to the next experiment's data.
# Reading: the fine-tune carried the band's gain (37 more band successes than the start, more than
# act_film_multi300_edge's 17 from a fresh init) but cost the inner square 20 and nominal 79, mostly as
# knock-overs. Whether the cost is the all-objects-far layouts or the fine-tune itself (lr 1e-4 again after
# the first run's 3e-5 end) is not separated here: act_film_multi300_more_ft_target_edge changes the first.
name: act_film_multi300_more_ft_edge
root: data/experiments/act_film_multi300_more_ft_edge
# Its start checkpoint, the five datasets and the band dataset (vla pipeline rebuilds them first).
needs:
  - experiment: act_film_multi300_more
    only: [collect, convert, train]
  - experiment: act_film_multi300_edge
    only: [collect, convert]
stages:
  - train:
      policy: act
      chunk_size: 50
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.film: true
      policy.use_vae: false
      policy.small_cnn_channels: [16, 32, 64, 64]
      policy.dim_model: 128
      policy.n_heads: 4
      policy.dim_feedforward: 512
      policy.n_encoder_layers: 2
      policy.n_decoder_layers: 1
      policy.n_vae_encoder_layers: 2
      init_from: data/experiments/act_film_multi300_more/act_film/checkpoints/015000
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - data/experiments/act_film_multi300_randomized_mix/lerobot
        - data/experiments/act_film_multi300_randomized_1000/lerobot
        - data/experiments/act_film_multi300_novae_bottle/lerobot
        - data/experiments/act_film_multi300_more/lerobot
        - data/experiments/act_film_multi300_edge/lerobot
      out: ${root}/act_film
      steps: 3000
      lr: 1.0e-4
      warmup_steps: 100
      batch_size: 64
      val_episodes: 50
      val_every: 1500
      save_every: 1500
      threads: 2
      num_workers: 1
      seed: 0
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
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1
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
