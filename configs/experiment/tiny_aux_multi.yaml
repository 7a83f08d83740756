# @package _global_
# Issue 5 on CPU, multi-task: does the recipe that took the tiny token policy to 75/100 on one task (DART
# demos, head=tokens, the auxiliary target-position loss) carry to all five tasks in one policy?
#   vla pipeline experiment=tiny_aux_multi        (about 2 h on 2 cores; reruns reuse finished stages)
# Collect: task=all, 600 episodes in two runs (seeds 0..349 and 350..599; episode i of a run does task
# i mod 5, so 120 per task), DART noise as in tiny_dart_cup300 (3 in 4 episodes perturbed, std 0.05 rad,
# tau 0.3 s). Convert writes aux.target_xy, the
# instructed object's start position. Train: tiny, head=tokens, the frozen MiniLM instruction encoder (so
# that held-out paraphrases can be tried), aux_target_weight 1.0 with the instruction embedding fed to the
# auxiliary head (policy.aux_language=true: with five tasks the keypoints alone cannot say which object is
# meant), 16,000 updates at batch 64 as tiny_aux_cup. Eval: 100 episodes per task on the test seeds from
# 100000, disjoint from training. Planned in session 20 before it ran.
# Measured (session 20, 2-core machine): collect 600 episodes in about 13.5 min (the expert: 563/600; the
# DART noise costs the bottle grasp: pick_green_bottle 84/120, every other task 119-120/120); convert 18.1
# min (563 episodes, 171,132 frames; the failed 37 skipped); train 30.4 min (16,000 updates; validation CE
# 1.087, target error 2.74 cm, against 0.945 and 1.1 cm for tiny_aux_cup's one task). Greedy, test seeds
# 100000.., 100 episodes per task:
#   step 16000: 3/500 (CI 0.2-1.7%): cup 0, box 3, bottle 0, move cup 0, move box 0;
#               no_grasp 281, knocked_over 208, wrong_object 1, stopped_short 5, dropped 2
# Added after the plan, to test whether it was under-trained (6 epochs, against tiny_aux_cup's 14): the run
# resumed into tiny_tokens_aux_to32000 with steps=32000 (the cosine re-spans 32,000 updates, so the lr
# rises back to 0.55x at 16,000: a warm restart), 35.2 more min (65.6 min in all, over the issue's 60):
#   step 32000: 7/500 (CI 0.7-2.9%): cup 0, box 5, bottle 0, move cup 1, move box 1;
#               no_grasp 297, knocked_over 184, stopped_short 8, timeout 3, dropped 1, wrong_object 0
#   (validation CE 1.032, target error 2.58 cm; inference 2.87 ms p50)
#   vla eval checkpoint=data/experiments/tiny_aux_multi/tiny_tokens_aux_to32000 task=all episodes=500
#     seed=100000 workers=2 sim.image_size=64 out=data/experiments/tiny_aux_multi/eval/nominal_to32000
# On the training scenes themselves (seeds 0..99, the layouts of the first 100 demos, no noise), step 32000
# scores 2/100 (no_grasp 62, knocked_over 35): it fails where it was trained too, so this is not a gap
# between training and test scenes but closed-loop error that 120 demos per task do not teach it to undo.
#   vla eval checkpoint=data/experiments/tiny_aux_multi/tiny_tokens_aux_to32000 task=all episodes=100
#     seed=0 workers=2 sim.image_size=64 out=data/experiments/tiny_aux_multi/eval/train_seeds_to32000
# The recipe does not carry: 120 demos per task (300 for the single task) in a scene where the target
# stands beside the other objects; it reaches the instructed object (wrong_object 0-1 of 500) but does not
# grasp it. The heldout-paraphrase eval was not run (at 1% nominal it would say nothing).
name: tiny_aux_multi
root: data/experiments/tiny_aux_multi
stages:
  - collect:
      task: all
      episodes: 350
      seed: 0
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes
  - collect:
      task: all
      episodes: 250
      seed: 350
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_b
  - convert:
      raw:
        - ${root}/episodes
        - ${root}/episodes_b
      out: ${root}/lerobot
      repo_id: local/tiny_aux_multi
      seed: 0
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: true
      dataset: ${root}/lerobot
      out: ${root}/tiny_tokens_aux
      steps: 16000
      batch_size: 64
      val_episodes: 25
      val_every: 4000
      save_every: 4000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_aux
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
      checkpoint: ${root}/tiny_tokens_aux
      task: all
      instructions: heldout
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/heldout_paraphrases
