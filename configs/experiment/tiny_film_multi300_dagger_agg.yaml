# @package _global_
# Issue 5 on CPU, multi-task: the DAgger round of tiny_film_multi300_dagger done as DAgger prescribes,
# with the two changes its result pointed to.
# tiny_film_multi300_dagger fine-tuned tiny_film_multi300_2core (59/500) on the 437 DAgger episodes alone
# and fell to 25/500; its control, the same fine-tune on the expert demonstrations, kept 20/150 against
# 19/150, so the DAgger data did the harm. Two reasons, both fixed here:
#   1. DAgger (Ross et al. 2011) trains on the aggregate of every round's data, not on the last round's
#      alone: train on the expert demonstrations' dataset (tiny_aux_multi300's) and the DAgger episodes'
#      as one (`vla train dataset=[<dir>,<dir>]`), with no second conversion of the demonstrations.
#   2. In the frames a policy drove, only the first step of a chunk's labels is the expert's answer to
#      that frame's state; a_t+1.. are its answers along the policy's own path (over 9 steps their motion
#      correlates 0.80 with the executed motion), so a chunked policy learns to repeat itself. convert now
#      writes `aux.driven` per frame and `vla train driven_chunk=first` (the default) keeps only chunk step
#      0 of those frames in the loss.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]    (the expert demos, if absent)
#   vla pipeline experiment=tiny_film_multi300_dagger only=[collect]    (the DAgger episodes, if absent)
#   vla pipeline experiment=tiny_film_multi300_dagger_agg
# Convert: the DAgger episodes again, now with aux.driven. Train: as tiny_film_multi300_dagger (init_from
# tiny_film_multi300_2core's 018000, 6,000 updates at lr 1e-4, 100 warm-up updates, cosine, batch 64,
# threads=2), on the aggregate (941 + 437 episodes; 50 held out across both). Eval: the first 150 test
# episodes, compared with the control's 20/150 and the base's 19/150; the 500-episode eval if it beats them.
# Planned in session 26, before it ran; the base run's 53.3 min plus this fine-tune exceed the issue's
# 60 minutes of training, which the note will say.
# Measured (session 26, 2-core machine): convert 10.8 min (437 episodes, 132,181 frames, 33,242 of them
#   driven); train 6,000 updates in 11.3 min (50 s of it opening both datasets and building the new
#   one's frame cache) on 1,328 episodes (401,292 frames; the driven frames are 8% of them); validation on
#   the 50 held-out episodes of both: CE 0.979, target error 1.95 cm. Training in all: 53.3 + 11.3 =
#   64.6 min, over the issue's 60.
#   Closed loop, ensemble m=0.1, the first 150 test episodes: 14/150 (9.3%, CI 5.6-15.1%; box 10, cup 4,
#   the other three 0) against the control's 20/150 and the base's 19/150 (DAgger data alone: 5/150).
#   The target was touched in 85 episodes (control 97, base 95) and grasped in 18 (29, 27).
#   Aggregating and keeping only chunk step 0 of the driven frames take away most of the harm of
#   tiny_film_multi300_dagger (5/150), but the DAgger round still does not help this policy. The
#   500-episode eval was not run (the plan ran it only if this beat the control).
name: tiny_film_multi300_dagger_agg
root: data/experiments/tiny_film_multi300_dagger_agg
stages:
  - convert:
      raw:
        - data/experiments/tiny_film_multi300_dagger/episodes
      out: ${root}/lerobot_dagger
      repo_id: local/tiny_film_multi300_dagger_agg
      seed: 0
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      init_from: data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
      driven_chunk: first
      dataset:
        - data/experiments/tiny_aux_multi300/lerobot
        - ${root}/lerobot_dagger
      out: ${root}/tiny_tokens_film
      steps: 6000
      lr: 1.0e-4
      warmup_steps: 100
      batch_size: 64
      val_episodes: 50
      val_every: 2000
      save_every: 2000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1_150
