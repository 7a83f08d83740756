# @package _global_
# Issue 5's 60% randomized with 80% nominal in one policy: the weight average of the start and its far-band
# fine-tune (WiSE-FT, Wortsman et al. 2022, "Robust fine-tuning of zero-shot models": interpolating the
# weights of a model and its fine-tune keeps most of the start's accuracy on its own distribution and most of
# the fine-tune's gain on the new one).
# Session 52 fine-tuned act_film_multi300_more (414/500 nominal, 276 randomized) on its five datasets plus
# 1,117 demos with the task object alone in randomized's far band (act_film_multi300_more_ft_target_edge):
# randomized rose to 299/500 (the band 109/214 against 72), but nominal fell to 348/500. Its control
# (act_film_multi300_more_ft_control: the same fine-tune on the five datasets alone, 381/500 nominal) showed
# that the renewed learning rate and the band data each cost part of the nominal scenes. The two endpoints
# are strong on different scenes; this run averages them.
# Plan:
# - Train: act_film_multi300_more_ft_target_edge's fine-tune exactly (init_from act_film_multi300_more's
#   final checkpoint, which keeps its normalization; its five datasets plus the target-only band demos;
#   lr 1e-4, warm-up 100, cosine to 1e-5; batch 64, threads 2, num_workers 1, seed 0; 50 validation
#   episodes) but 2,800 updates in place of 3,000, so that it fits issue 5's hour: 3,000 took 725 s plus 15 s
#   of set-up, 1.4 s over it.
# - Average: the mean of the start's and the fine-tune's final weights, weights [0.5, 0.5] (alpha = 0.5,
#   chosen before the run; no other alpha is scored on the test seeds), with the vla average stage into
#   ${root}/wise (step 2800, and last); that checkpoint is the result.
# - Time rule: act_film_multi300_more's training and set-up (2,861 s in session 50; when it is trained again
#   from rebuilt data, that run's own summary.json, the larger of the two) plus this run's training, set-up
#   and averaging (wise/summary.json's seconds) must stay within 3,600 s, or the result is reported and does
#   not count for issue 5. If the start's time leaves less than 700 s, the fine-tune's steps are cut to fit
#   at ft_target_edge's 0.236 s per update (with 20 s for set-up and averaging), committed before it runs.
#   Rate rule: if update 510 is reached after more than 120 s, the run is stopped,
#   deleted and its steps cut to fit, committed before the restart.
# - Eval: greedy, the ensemble m = 0.1, the 500 test seeds from 100000: randomized, then nominal, then
#   held-out paraphrases. Paired by seed with the endpoints where their per-seed results are on disk (the
#   evals are deterministic, so the start's can be rerun: act_film_multi300_more 'only=[eval]').
#   vla pipeline experiment=act_film_multi300_more_wise_target_edge
# Planned in session 53 before any of it ran (the average became a pipeline stage, vla average, before it
# ran too).
name: act_film_multi300_more_wise_target_edge
root: data/experiments/act_film_multi300_more_wise_target_edge
# The start checkpoint, the five datasets and the band dataset: one command rebuilds all of it from a bare
# checkout (vla pipeline runs these first, reusing what is done).
needs:
  - experiment: act_film_multi300_more
    only: [collect, convert, train]
  - experiment: act_film_multi300_more_ft_target_edge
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
        - data/experiments/act_film_multi300_more_ft_target_edge/lerobot
      out: ${root}/act_film
      steps: 2800
      lr: 1.0e-4
      warmup_steps: 100
      batch_size: 64
      val_episodes: 50
      val_every: 1400
      save_every: 1400
      threads: 2
      num_workers: 1
      seed: 0
  - average:
      checkpoints:
        - data/experiments/act_film_multi300_more/act_film/checkpoints/015000
        - ${root}/act_film/checkpoints/002800
      weights: [0.5, 0.5]
      out: ${root}/wise
      seed: 0
  - eval: &eval
      checkpoint: ${root}/wise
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
      <<: *eval
      condition: nominal
      out: ${root}/eval/nominal_ensemble0.1
  - eval:
      <<: *eval
      condition: nominal
      instructions: heldout
      out: ${root}/eval/heldout_paraphrases_ensemble0.1
