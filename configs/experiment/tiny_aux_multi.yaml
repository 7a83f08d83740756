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
