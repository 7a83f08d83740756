# @package _global_
# Issue 5 on CPU, multi-task: one DAgger round on the best policy, tiny_film_multi300_2core (59/500 with
# the temporal ensemble). scripts/probe_drift.py showed what fails: rolled out, the policy leaves the
# expert's joint path (0.12-0.18 rad from step 60 on) into states that no demonstration visits, DART's
# random perturbations included, and it knocks objects over or misses the grasp there.
# DAgger (Ross et al. 2011) labels the states the policy itself reaches: `vla collect driver.checkpoint=`
# lets the trained policy drive each episode (ensemble m=0.1, as it is evaluated) until a handover time
# uniform in [0.5, 5.0] s, drawn from the episode seed, after which the expert drives to the end; the
# expert labels every frame from the measured state (vla.rollout.driver). Episodes the expert cannot
# finish from where the policy left them are dropped by convert, as failed demonstrations are.
#   vla pipeline experiment=tiny_film_multi300_2core only=[train]      (the driving checkpoint, if absent)
#   vla pipeline experiment=tiny_film_multi300_dagger
# Collect: task=all, 500 episodes on seeds 2000.. (disjoint from the training demos' 0..999 and the test
# seeds 100000..), 64 px. Convert: those alone. Train: fine-tune tiny_film_multi300_2core's 018000
# (`init_from`: its weights and its action bounds) on the DAgger dataset, the same policy config, lr
# 1e-4 (a third of the base run's peak) with 100 warm-up updates and cosine decay over 6,000 updates,
# batch 64, threads=2. Eval: as tiny_film_multi300_2core's ensemble eval, on the same test seeds.
# Planned in session 25, before it ran; the base run's 53.3 min plus this fine-tune exceed the issue's
# 60 minutes of training, which the note will say.
# Measured (session 25, 2-core machine, nothing else running):
#   collect 500 episodes in 15.4 min (32.5 episodes/min with the policy driving); the expert finished 437
#   (cup 87, box 100, bottle 70, move cup 82, move box 98 of 100); the policy drove 83 steps (2.8 s) per
#   episode on average, a quarter of the kept frames (33,242 of 132,181), its targets 0.017 rad from the
#   expert's labels there on average. Convert 13.1 min. Fine-tune 6,000 updates in 13.9 min (7.2 updates/s,
#   plus 1 min building the frame cache); validation on its own 25 held-out DAgger episodes: CE 0.977,
#   target error 1.97 cm. Training in all: 53.3 + 13.9 = 67.2 min, over the issue's 60.
#   Closed loop, ensemble m=0.1, the 500 test episodes:
#     25/500 (5.0%, CI 3.4-7.3%; box 22, cup 1, move cup 1, move box 1, bottle 0) against the base's 59/500;
#     no_grasp 394 (318), knocked_over 60 (70); the target touched in 223 episodes (295), grasped in 31 (92).
#   Held-out action error on the base dataset's 50 held-out episodes (scripts/probe_action_error.py):
#     0.0224 rad against the base's 0.0218 (right arm 0.0590 against 0.0550, waist 0.0575 against 0.0594).
#   One DAgger round, fine-tuned on the new episodes alone, makes the policy worse; the same fine-tune on
#   the expert demonstrations does not (tiny_film_multi300_dagger_control: 20/150 against the base's 19/150
#   and this run's 5/150 on the first 150 test episodes; 2/150 at this run's 2,000 updates).
#   A likely reason, measured on the DAgger episodes: a chunk's labels a_t..a_t+9 in the driven frames are
#   the expert's one-step corrections from the states the policy itself went on to reach, so they follow
#   the policy's own path (over 9 steps the label's motion correlates 0.80 with the executed motion on the
#   waist and right arm; a_t+9 is 0.058 rad from the executed target at t+9) rather than the expert's
#   chunk from s_t. A chunked policy trained on them partly learns to repeat itself. Labelling each
#   driven frame with the expert's own k-step continuation from that state (a copy of the simulation
#   run forward under the expert) is the fix to try next.
name: tiny_film_multi300_dagger
root: data/experiments/tiny_film_multi300_dagger
stages:
  - collect:
      task: all
      episodes: 500
      seed: 2000
      workers: 2
      sim.image_size: 64
      driver.checkpoint: data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
      driver.handover: [0.5, 5.0]
      out: ${root}/episodes
  - convert:
      raw:
        - ${root}/episodes
      out: ${root}/lerobot
      repo_id: local/tiny_film_multi300_dagger
      seed: 0
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      init_from: data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000
      driven_chunk: all    # as it ran in session 25, before convert wrote aux.driven (the default is first)
      dataset: ${root}/lerobot
      out: ${root}/tiny_tokens_film
      steps: 6000
      lr: 1.0e-4
      warmup_steps: 100
      batch_size: 64
      val_episodes: 25
      val_every: 2000
      save_every: 2000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/nominal_ensemble0.1
