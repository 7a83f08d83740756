# @package _global_
# Issue 5 on CPU, multi-task: tiny_film_multi300 (FiLM, 20/500 after 14,000 updates on one core beside
# another run) given the whole machine for the issue's 60 minutes. It was at 3.3 epochs and still
# underfitting (train CE 1.05, validation 1.07), and session 20's plain policy doubled its successes from
# 16,000 to 32,000 updates, so the question is how far more updates take FiLM.
#   vla pipeline experiment=tiny_aux_multi300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_film_multi300_2core
# Everything as tiny_film_multi300 (the same 1,000-episode dataset, tiny, head=tokens, frozen MiniLM, FiLM,
# aux_target_weight 1.0, aux_language=false, batch 64, seed 0) except: threads=2 with nothing else on the
# machine, and 18,000 updates. Planned in session 22 at 22,000, the number 60 minutes give at the 7.0-7.2
# updates/s measured over 150 updates (DDP over two single-thread processes made 6.0-6.6); the first
# 3,000 updates of that run went at 5.5 updates/s (66 min for 22,000), so it was stopped and the plan cut
# to 18,000 (55 min at 5.5) before it ran again. Eval as tiny_film_multi300: greedy, 100 episodes per task
# on the test seeds from 100000.
# Measured (session 22, 2-core machine, nothing else running): train 53.3 min (3,200 s; the frame cache was
# already built, which took 2.4-2.7 min in session 21), 5.7 updates/s on average; validation CE 1.047
# (tiny_film_multi300: 1.074), target error 2.12 cm (2.23). Greedy, test seeds 100000.., 100 per task:
#   31/500 (CI 4.4-8.7%) against tiny_film_multi300's 20/500 (CI 2.6-6.1%): cup 3, box 25 (CI 18-34%),
#   bottle 0, move cup 2, move box 1; knocked_over 263, no_grasp 168, stopped_short 19, dropped 14,
#   timeout 3, wrong_object 2 (0.4%); inference 3.1 ms p50
#   vla eval checkpoint=data/experiments/tiny_film_multi300_2core/tiny_tokens_film task=all
#     condition=nominal episodes=500 seed=100000 workers=2 sim.image_size=64 video=true video_episodes=1
#     out=data/experiments/tiny_film_multi300_2core/eval/nominal
# 29% more updates and validation CE down 0.027 give 31 against 20 successes, the CIs overlapping; the gain
# is nearly all pick_blue_box (25 against 7). Still far from the issue's 60%.
# Held-out paraphrases (instructions=heldout, the same seeds): 35/500 (CI 5.1-9.6%; cup 2, box 24, bottle 0,
# move cup 6, move box 3; wrong_object 2), as on the training wording. condition=randomized (hues, light,
# camera offsets and positions the nominal demos never show): 6/500 (CI 0.6-2.6%; cup 3, box 2, move box 1;
# knocked_over 278, no_grasp 186, wrong_object 3). Both evals were added after the plan.
# Chunk execution, nominal, the same seeds (added after the plan; the evals above are open loop, r = k = 10):
#   receding r=5: 1/500 (CI 0.0-1.1%; no_grasp 457): re-planning mid-chunk breaks the grasp, as it did for
#     tokens_cup_ablations' single-task policy (1/100 against 42/100)
#   ensemble m=0.1: 59/500 (11.8%, CI 9.3-14.9%; cup 13, box 43, bottle 3, move cup 0, move box 0;
#     knocked_over 70, no_grasp 318, stopped_short 32, timeout 11, dropped 10, wrong_object 0;
#     444 policy calls per episode, 3.5 ms p50; 19.6 min for the 500 episodes)
# The ensemble nearly doubles open loop (CIs apart): the averaged chunks knock far fewer objects over (70
# against 263), though most of those episodes still end without a grasp.
# Held-out paraphrases with the ensemble (m=0.1, added after the plan): 49/500 (9.8%, CI 7.5-12.7%;
#   cup 7, box 41, bottle 0, move cup 1, move box 0; knocked_over 78, no_grasp 331, wrong_object 0).
# Ensemble m=0.01 (session 23, the same seeds): 39/500 (7.8%, CI 5.8-10.5%; cup 11, box 24, bottle 3,
#   move cup 1, move box 0; no_grasp 381, knocked_over 43, stopped_short 24, dropped 9, timeout 4,
#   wrong_object 0; 451 calls per episode): below m=0.1's 59/500. The heavier averaging knocks fewer
#   objects over but closes on fewer of them.
# Ensemble m=0.3 and m=1.0 (session 26, the first 150 test episodes, where m=0.1 scores 19/150; larger m
#   weights the older predictions more): m=0.3 13/150 (CI 5.1-14.3%; knocked_over 48, no_grasp 68),
#   m=1.0 3/150 (CI 0.7-5.7%; knocked_over 74, no_grasp 54; 401 calls per episode). Over m in
#   {0.01, 0.1, 0.3, 1.0}, m=0.1 is best: heavier averaging (m -> 0) misses more grasps, leaning on old
#   predictions (m large) knocks more objects over.
name: tiny_film_multi300_2core
root: data/experiments/tiny_film_multi300_2core
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: false
      policy.film: true
      dataset: data/experiments/tiny_aux_multi300/lerobot
      out: ${root}/tiny_tokens_film
      steps: 18000
      batch_size: 64
      val_episodes: 50
      val_every: 4500
      save_every: 4500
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
      video: true
      video_episodes: 1
      out: ${root}/eval/nominal
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/heldout_paraphrases
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/randomized
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: receding
      executor.replan_interval: 5
      out: ${root}/eval/nominal_receding5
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
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/eval/heldout_paraphrases_ensemble0.1
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.01
      out: ${root}/eval/nominal_ensemble0.01
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.3
      out: ${root}/eval/nominal_ensemble0.3_150
  - eval:
      checkpoint: ${root}/tiny_tokens_film
      task: all
      condition: nominal
      episodes: 150
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 1.0
      out: ${root}/eval/nominal_ensemble1.0_150
