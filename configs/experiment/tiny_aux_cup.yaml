# @package _global_
# Issue 5 on CPU: does an auxiliary localization loss make the behavior-cloned token policy pick up the red
# cup more often? The same 300 DART cup demos, policy and schedule as grpo_dart_cup's train stage
# (tiny, head=tokens, 16,000 updates at batch 64, seed 0), plus policy.aux_target_weight=1.0: an MLP on the
# camera keypoints alone predicts the cup's start position (aux.target_xy, which vla convert now writes
# from each episode's randomization), so the keypoints must find the cup. Every other weight starts as in
# grpo_dart_cup's tiny_tokens run, which is the side-by-side baseline (no auxiliary loss).
#   vla pipeline experiment=tiny_dart_cup300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=tiny_aux_cup
# Failures of the baseline's step-8000 checkpoint on the test seeds 100000..100099: no_grasp 45,
# knocked_over 23 (32/100 success).
# Planned before it ran (session 18): the 300 demos re-converted with the label (the first conversion had
# none), then this train stage, then greedy evals of its steps 8000 and 16000 on the test seeds (100
# episodes, 64 px), and, side by side on the same machine, the baseline (grpo_dart_cup's tiny_tokens,
# whose session-16 rebuild stopped at step 8000) resumed to step 16000 and evaluated the same way:
#   vla eval checkpoint=<run>/checkpoints/<step> task=pick_red_cup episodes=100 seed=100000 workers=2
#     sim.image_size=64 out=<run>/eval_<step>
# The comparison is at matched steps (8000 and 16000); one seed each, so a difference under about 14
# points (the two 95% intervals overlapping) is not read as an effect.
# Measured (session 18, 2-core AMD EPYC): the re-conversion took 16.4 min (the videos came out byte for byte
# the same); the training 55.3 min (3,320 s, 16,000 updates; validation CE 0.984 against the baseline's
# 0.991 at step 8000, 0.945 against 0.956 at 12000; the keypoint MLP's validation error 1.12 cm at step
# 8000, 1.11 at 12000). Greedy success on the test seeds 100000..100099 (failures in brackets):
#   step  8000: aux 17/100 (no_grasp 76, knocked_over 7)   baseline 32/100 (no_grasp 45, knocked_over 23)
#   step 12000: aux 67/100 (no_grasp 15, knocked_over 18)  baseline 47/100 (no_grasp 33, knocked_over 19)
#   step 16000: aux 75/100 (CI 66-82%; no_grasp 16, knocked_over 8, dropped 1)
#                                                          baseline 47/100 (CI 38-57%; no_grasp 35, knocked_over 18)
# and, added after the plan, on the validation seeds 200000..200099 at step 16000: aux 61/100, baseline
# 40/100. The trained policy (step 16000) gains +28 on the test seeds and +21 on validation; mid-training
# (step 8000, lr still high) it was 15 below. Frozen-keypoint probe (scripts/probe_target.py, an MLP of
# the auxiliary head's shape fitted on 8,000 training frames, scored on 939 validation frames): the cup's
# start position to 1.07 cm (step 8000) and 1.03 cm (16000) with the loss, 2.61 and 2.52 cm without it;
# guessing the mean position, 7.53 cm.
# Under condition=randomized (hues, light and camera offsets nominal never samples, positions +-15 cm;
# test seeds, step 16000):
# aux 27/100 (CI 19-36%; no_grasp 47, knocked_over 26), baseline 7/100 (CI 3-14%; no_grasp 71).
# Between steps 8000 and 12000: the run resumed from its step-8000 state into tiny_tokens_aux_from8000
# with save_every=1000 (its step 12000 has the same 36 tensors, bit for bit), stopped after 12000. Test
# seeds: 50/100 at step 9000 (no_grasp 38, knocked_over 10), 51 at 10000, 56 at 11000 (no_grasp 38,
# knocked_over 6). So step 8000's 17 is a dip, and success then climbs 50, 51, 56, 67 to 75 at 16000.
name: tiny_aux_cup
root: data/experiments/tiny_aux_cup
stages:
  - train:
      policy: tiny
      policy.head: tokens
      policy.aux_target_weight: 1.0
      dataset: data/experiments/tiny_dart_cup300/lerobot
      out: ${root}/tiny_tokens_aux
      steps: 16000
      batch_size: 64
      val_episodes: 20
      val_every: 4000
      save_every: 4000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens_aux
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/aux
