# @package _global_
# Issue 5 on CPU, multi-task, with the single task's amount of data: tiny_aux_multi (120 DART demos per
# task, 7/500) changed in one thing, 300 demos per task as tiny_aux_cup had, so 1,500 episodes. Does the
# recipe that took one task to 75/100 carry to five when each task gets as many demos?
#   vla pipeline experiment=tiny_aux_multi300        (about 2.5 h on 2 cores; reruns reuse finished stages)
# Collect: task=all, 1,500 episodes in three runs of 500 (seeds 0..499, 500..999, 1000..1499; episode i of
# a run does task i mod 5, so 100 per task per run), DART noise as in tiny_aux_multi (3 in 4 episodes
# perturbed, std 0.05 rad, tau 0.3 s). Convert writes aux.target_xy. Train: tiny, head=tokens, frozen
# MiniLM, aux_target_weight 1.0, aux_language=true, batch 64 as tiny_aux_multi; 30,000 updates, so that the
# run stays inside the issue's 60 minutes on this machine (16,000 took 30.4 min in session 20); about 4
# epochs of these frames. Eval: 100 episodes per task on the test seeds from 100000, disjoint from training.
# Planned in session 21 before it ran.
name: tiny_aux_multi300
root: data/experiments/tiny_aux_multi300
stages:
  - collect:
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
      task: all
      episodes: 500
      seed: 500
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_b
  - collect:
      task: all
      episodes: 500
      seed: 1000
      workers: 2
      sim.image_size: 64
      noise.std: 0.05
      noise.tau: 0.3
      noise.episodes_fraction: 0.75
      out: ${root}/episodes_c
  - convert:
      raw:
        - ${root}/episodes_a
        - ${root}/episodes_b
        - ${root}/episodes_c
      out: ${root}/lerobot
      repo_id: local/tiny_aux_multi300
      seed: 0
  - train:
      policy: tiny
      policy.head: tokens
      policy.language: minilm
      policy.aux_target_weight: 1.0
      policy.aux_language: true
      dataset: ${root}/lerobot
      out: ${root}/tiny_tokens_aux
      steps: 30000
      batch_size: 64
      val_episodes: 50
      val_every: 5000
      save_every: 5000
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
