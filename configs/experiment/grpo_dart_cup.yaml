# @package _global_
# Issue 6 on CPU: GRPO on pick_red_cup task success, starting from the token-head tiny policy
# behavior-cloned on the 300 DART cup demos of tiny_dart_cup300. The BC start and the GRPO result are
# evaluated greedily on the same 100 seeds (100000..100099), disjoint from every training rollout
# (collect seeds 0..299; GRPO group seeds >= 1,000,000).
#   vla pipeline experiment=tiny_dart_cup300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=grpo_dart_cup
# Tokens are sampled at temperature 0.5: at T=1 the per-(step, DOF) independent samples of the earlier
# 120-demo start jittered the hand enough that 1 of 64 iteration-1 rollouts succeeded.
# Measured (session 4): BC 42/100; GRPO with loss_agg=rollout, 36 iterations in 55 min, 53/100 (55/100 at
# iteration 30); with loss_agg=token 3/100 after 15 iterations. Session 5 resumed the loss_agg=rollout run
# to the 90-minute budget (55 iterations): 58/100 at iteration 40, 35/100 at 50, 46/100 at 55. The
# measurement with its time limit and the greedy evals every 10 iterations is scripts/bench_grpo.py
# (--resume continues a run; the note of issue 6 has the commands).
# Session 6, rebuilt on a faster CPU (BC start 36/100): lr 1e-4 for the full 90 min (73 iterations) fell to
# 3/100 at iteration 40 and 7/100 at the end (KL to the start 0.70).
# Session 7, with a KL anchor (kl_coef=0.1, lr 5e-5, T=0.4; 74 iterations in 90 min): greedy 38, 41, 39,
# 57, 43, 33, 30/100 at iterations 10..70 and 41/100 at the end (+5; KL to the start 0.02-0.03).
# Session 8, early stopping on validation seeds 200000..200099 (scripts/bench_grpo.py --val-seed 200000):
# that run selects iteration 40 (validation 52/100), test 57/100 (+21). A second run, seed=1, 79 iterations
# in 90 min: validation 41, 43, 51, 51, 42, 40, 29, 48 at iterations 10..70 and 79; the selected iteration
# 30 scores 50/100 on the test seeds (+14).
# Session 9, planned and committed before the run (rule unchanged: validation selection): seed=2, the same
# settings plus lr_decay_iterations=60 lr_min_ratio=0.1 (both runs above peaked at iterations 30-40),
# into data/experiments/grpo_dart_cup/bench_decay_seed2. Measured on that machine (BC start 47/100 test,
# 40/100 validation): 91 iterations in 90 min (the 91st finished after the stop signal); test 48, 50, 51,
# 50, 48, 59, 52, 61, 57/100 at iterations 10..90 and 55/100 at 91; validation 48, 45, 55, 48, 47, 42, 53,
# 50, 51, 61. Selected: iteration 91, test 55/100 (+8). Without the 91st: iteration 30, 51/100 (+4).
# Iterations 90 and 91 finished after the 90 minutes (an unheard stop, see run 8): without them the last is
# 89 (validation 47/100, test 56/100), and the rule selects iteration 30: 51/100, +4 (session 15).
# Session 10, planned and committed before the run: the three GRPO runs all ended near 50-60/100 whatever
# their start (36, 36, 47), so this run starts from the same BC run's step-4000 checkpoint
# (tiny_tokens/checkpoints/004000; step 8000 if its greedy test success lies outside 20-80/100). Run 1/2's
# settings (constant lr 5e-5, kl_coef 0.1, T 0.4, 8 groups of 8), seed 3, 75 minutes, checkpoints selected
# on 200 validation episodes (--val-episodes 200, seeds 200000..200199), into bench_step4000_seed3. The
# gain is reported against that start, and the result is also set beside the fully trained BC (47/100).
# Measured: step 4000 scored 0/100, so the run started from step 8000 (test 32/100, validation 58/200). 87
# iterations in 75 min; test 34, 33, 27, 28, 36, 18, 22, 35/100 at iterations 10..80 and 41/100 at 87;
# validation 64, 48, 55, 55, 56, 39, 50, 65, 83/200. Selected: iteration 87, test 41/100 (+9). Extended
# afterwards (bench_grpo --resume --minutes 90, decided after seeing the 75-min result) to 105 iterations:
# test 51, 30, 38/100 at iterations 90, 100, 105, validation 96, 46, 49/200; selected iteration 90, +19.
# Session 12, planned and committed before the run (run 5): run 4's start and settings (step-8000 start,
# T 0.4, lr 5e-5, kl_coef 0.1, 8 groups of 8, loss_agg rollout), seed 4, the full 90 minutes from the
# outset, rollouts cut at max_steps=330 of the task's 420 (over run 4's 1,189 successful eval episodes, 95%
# ended by step 325), greedy evals every 10 iterations, selection on the same 200 validation episodes; run
# 4's baseline evals (test 32/100, validation 58/200) are reused. Into bench_step8000_seed4:
#   scripts/bench_grpo.py --checkpoint data/experiments/grpo_dart_cup/tiny_tokens/checkpoints/008000
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_step8000_seed4 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 5e-5 --seed 4 --workers 2
#     --episodes 100 --eval-every 10 --val-seed 200000 --val-episodes 200 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330
# Amended while run 5's GRPO was at iteration 5, before any of its evals: run 4's greedy success swung by
# 25 points between checkpoints 10 iterations apart (validation 96/200 at 90, 46/200 at 100), so the
# selection pool also holds, at every evaluated iteration i, the uniform average of the weights of
# iterations i-9..i (checkpoint averaging, vla.policies.average_checkpoints), evaluated on the same
# validation seeds; the selected candidate's test success is run 5's result (the plain checkpoints'
# selection is reported beside it). After the run:
#   scripts/bench_grpo.py <the same arguments> --eval-only --average 10
# Measured (run 5): 126 iterations (9,608 rollouts) in 90.1 min, KL to the start 0.028 at the end; test
# 28, 39, 45, 33, 34, 49, 23, 34, 39, 40, 51, 38/100 at iterations 10..120 and 51/100 at 126; validation
# 40, 73, 80, 50, 60, 82, 36, 66, 74, 68, 95, 64/200 and 74/200 (BC: 58/200). The plain checkpoints'
# selection: iteration 110 (validation 95/200), test 51/100 (CI 41-61%), +19.
# The averages (--average 10) scored 56, 50, 62, 47, 57, 89, 67, 71, 71, 65, 86, 64, 74/200 on validation
# at the same iterations: none beat iteration 110's 95, so the amended rule also selects it: +19.
# Session 13, planned and committed before the run (run 6). Runs 2, 4 and 5 started from 36, 32 and 32/100
# and their validation selections all ended at 50-51/100 on the test seeds; run 3 started at 47 and ended
# at 55. So, as session 10 planned, this run starts lower: the BC run above resumed from its step-4000
# state (tiny_tokens_from4000, the same config, save_every=1000; resuming repeats the uninterrupted run,
# which step 8000 checks), and the start is the earliest of its steps 5000, 6000, 7000 whose greedy test
# success (seeds 100000..100099) lies within 20-80/100 (step 8000 if none does). Conditioning on crossing
# 20 biases that start's measured success up, so the gain below is, if anything, understated. Run 5's
# settings otherwise, seed 5, 90 minutes, greedy evals every 10 iterations, selection on the same 200
# validation episodes among the plain checkpoints (run 5's averages never beat its best checkpoint):
#   scripts/bench_grpo.py --checkpoint data/experiments/grpo_dart_cup/tiny_tokens_from4000/checkpoints/<step>
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_low_start_seed5 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 5e-5 --seed 5 --workers 2
#     --episodes 100 --eval-every 10 --val-seed 200000 --val-episodes 200 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330
# Measured (run 6): step 5000 scored 22/100 on the test seeds (41/200 validation), so the run started
# there (the resumed BC run's step 8000 equals the original's bit for bit). Sampled success at T 0.4 stayed
# at 0.10-0.13 per 10 iterations (the start's was 0.08-0.15), so dynamic filtering resampled about half the
# groups: 61 iterations (7,408 rollouts) in 90 min, the 61st finishing after the stop signal (92.0 min),
# KL to the start 0.018. Test 20, 24, 29, 24, 10, 14/100 at iterations 10..60 and 23/100 at 61; validation
# 20, 38, 43, 32, 18, 27, 26/200. Selected: iteration 30 (validation 43/200), test 29/100 (CI 21-39%), +7.
# The lower start learned less, not more: at 22/100 too few rollouts succeed for the group advantages.
# Run 7 (session 14), planned before it ran: back at run 5's start (step 8000 of tiny_tokens, 32/100 test,
# 58/200 validation; both evals reused: eval_bc through --baseline-eval, val_bc copied into --out first),
# with the learning rate front-loaded: lr 1e-4 decaying linearly to 0.1x at the last iteration that fits in
# the 90 minutes (lr_decay_iterations=75 lr_min_ratio=0.1; mean 5.5e-5 over the decay, about run 5's
# constant 5e-5). First planned as lr_decay_iterations=120 for run 5's 126 iterations; stopped after 9
# iterations and no eval, because this machine ran 1.6x slower than in session 12 (a greedy eval episode
# 1.70 s against 1.08 s, one worker or two; a rollout 0.74 s against 0.50 s), so about 78 iterations fit,
# and restarted from scratch with 75. Why: at 1e-4 without an anchor (sessions 7-8) the gain came in 40 min
# and then collapsed; kl_coef 0.1 held run 5's KL at 0.02-0.03; the decay held run 3's gains late, where
# run 5's checkpoints swung by up to 26 points. Run 5's settings otherwise (T 0.4, kl_coef 0.1, 8x8,
# loss_agg rollout, max_steps 330), seed 6, 90 minutes, evals every 10 iterations, selection on the same
# 200 validation episodes among the plain checkpoints:
#   scripts/bench_grpo.py --checkpoint data/experiments/grpo_dart_cup/tiny_tokens/checkpoints/008000
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_lr_decay_seed6 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 1e-4 --seed 6 --workers 2
#     --episodes 100 --eval-every 10 --val-seed 200000 --val-episodes 200 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330
#     --grpo-set lr_decay_iterations=75 --grpo-set lr_min_ratio=0.1
#     --baseline-eval data/experiments/grpo_dart_cup/bench_step8000_seed4/eval_bc
# Measured (run 7): 83 iterations (6,648 rollouts) in 90 min, the 83rd finishing after the stop signal
# (92.0 min); the machine's speed varied during the run (0.47-0.82 s per rollout), so the lr reached its
# floor at iteration 76. Sampled success at T 0.4 0.27-0.35 per 10 iterations; KL to the start 0.016 at
# the end. Test 47, 44, 34, 42, 40, 40, 46, 33/100 at iterations 10..80 and 43/100 at 83; validation 62,
# 86, 59, 62, 64, 65, 80, 66, 94/200. Selected: iteration 83 (validation 94/200), test 43/100 (CI 34-53%),
# +11. The front-loaded lr gained early (+15 at iteration 10) but did not climb further.
# Run 8 (session 15), planned before it ran: run 5's recipe unchanged (its start, lr 5e-5 constant, T 0.4,
# kl_coef 0.1, 8x8, loss_agg rollout, max_steps 330, 90 minutes, evals every 10 iterations, selection on
# the same 200 validation episodes among the plain checkpoints) with a new seed, 7. Why: run 5 and run 4
# (the same recipe without the 330-step cut; after it was extended to 90 minutes) gave +19 each, and no
# change tried since (a lower start, a front-loaded lr) beat them; another seed measures the recipe's
# spread. The test seeds are evaluated for the selected and the last checkpoint first (--test selected; the
# selection reads validation alone), then for the rest (--eval-only --test all) for the plot. Both BC evals
# reused (eval_bc through --baseline-eval, val_bc copied first):
#   scripts/bench_grpo.py --checkpoint data/experiments/grpo_dart_cup/tiny_tokens/checkpoints/008000
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_recipe5_seed7 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 5e-5 --seed 7 --workers 2
#     --episodes 100 --eval-every 10 --val-seed 200000 --val-episodes 200 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330 --test selected
#     --baseline-eval data/experiments/grpo_dart_cup/bench_step8000_seed4/eval_bc
# Measured (run 8): this machine ran slower than in session 12 (0.68 s per rollout against 0.50), so 84
# iterations (6,776 rollouts) finished within the 90 minutes, against run 5's 126. The stop signal at 90
# minutes went unheard (a background job starts with SIGINT ignored; runs 6 and 7 had the same fault), and
# the process was killed 120 s later, after iterations 85-87: they count for nothing, and the evals ran
# again with --eval-only --last-iteration 84 (bench_grpo now counts only the iterations finished when the
# limit strikes, and its SIGINT reaches the child). Sampled success at T 0.4 0.25-0.33 per 10 iterations;
# KL to the start 0.024 at the end. Validation 46, 50, 53, 65, 65, 69, 74, 38/200 at iterations 10..80 and
# 45/200 at 84; test 34, 33, 28, 26, 50, 45, 47, 38/100 and 26/100 at 84. Selected: iteration 70
# (validation 74/200), test 47/100 (CI 38-57%), +15.
# Run 7 within its budget: its iterations 82 and 83 finished after its 90 minutes (the same unheard stop),
# so its last counted iteration is 81 (validation 76/200, test 51/100); the rule then selects iteration 20
# (validation 86/200): 44/100, +12, where iteration 83 (+11) was reported before.
# Run 9 (session 16), planned before it ran: run 5's recipe unchanged (lr 5e-5 constant, T 0.4, kl_coef 0.1,
# 8x8, loss_agg rollout, max_steps 330, 90 minutes, evals every 10 iterations, selection on the same 200
# validation episodes among the plain checkpoints, amended to 100 below) with a new seed, 8: the recipe's
# third seed, to measure its spread (runs 5 and 8: +19, +15). This session's checkout holds no data, so the
# start was rebuilt from these configs first: `vla pipeline experiment=tiny_dart_cup300
# only=[collect,convert]`, then this config's train stage, stopped once its step-8000 checkpoint was
# written; both BC evals run again (no --baseline-eval). If the rebuilt start's test success lies outside
# 20-80/100 the run does not count for issue 6. Amended before the run started (while the start trained):
# the rebuild took about 45 of the session's 180 minutes, and 200 validation episodes per checkpoint (about
# 2.7 min each, up to 13 checkpoints) would not fit after the 90 minutes of GRPO, so the selection uses 100
# validation episodes (seeds 200000..200099, as runs 1-3); the rule is otherwise unchanged.
#   scripts/bench_grpo.py --checkpoint data/experiments/grpo_dart_cup/tiny_tokens/checkpoints/008000
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_recipe5_seed8 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 5e-5 --seed 8 --workers 2
#     --episodes 100 --eval-every 10 --val-seed 200000 --val-episodes 100 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330 --test selected
# Measured (run 9): the rebuilt start scored 32/100 on the test seeds (as before the rebuild) and 32/100 on
# validation. 79 iterations (6,232 rollouts) in 90 min, the stop heard at the limit (exit 130, none after
# it); sampled success at T 0.4 0.26, 0.31, 0.36, 0.33, 0.34 per 10 iterations; KL to the start 0.024 at
# the end. Validation 29, 34, 40, 34, 47, 28, 44/100 at iterations 10..70 and 42/100 at 79. Selected:
# iteration 50 (validation 47/100), test 41/100 (CI 32-51%), +9. The last checkpoint (79) scored 49/100
# on the test seeds (+17), but the rule does not select it.
# Run 10 (session 17), planned before it ran: run 5's recipe unchanged (lr 5e-5 constant, T 0.4, kl_coef 0.1,
# 8x8, loss_agg rollout, max_steps 330, 90 minutes) with seed 9, on the start rebuilt in session 16 (kept on
# this session's machine), with token sampling 4x faster (f04cbb1). What changes is the selection: greedy
# evals every 5 iterations and at the last one on 100 validation episodes (seeds 200000..200099), the
# checkpoint with the best validation success selected (ties: the earliest), its test success reported.
# Why: in runs 5-9 greedy success differs by up to 26 points between checkpoints 10 iterations apart and
# barely follows its neighbours, so twice the candidates at 100 episodes each cost what 200 episodes every
# 10 iterations cost and give the selection more of the run's good checkpoints to find.
#   scripts/bench_grpo.py --checkpoint data/experiments/grpo_dart_cup/tiny_tokens/checkpoints/008000
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_recipe5_seed9 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 5e-5 --seed 9 --workers 2
#     --episodes 100 --eval-every 5 --val-seed 200000 --val-episodes 100 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330 --test selected
# Measured (run 10): the start 32/100 on the test seeds, 32/100 on validation (as in session 16). 80
# iterations (6,192 rollouts) in 90.1 min, the stop heard at the limit; 1.42 rollouts/s against run 9's 1.39
# (the faster sampling is within the machine's day-to-day spread); sampled success at T 0.4 0.26, 0.32, 0.32,
# 0.35, 0.30, 0.33, 0.35, 0.33 per 10 iterations; KL to the start 0.023 at the end. Validation 31, 33, 26,
# 36, 47, 33, 26, 34, 39, 33, 38, 37, 33, 37, 36/100 at iterations 5..75 and 28/100 at 80. Selected:
# iteration 25 (validation 47/100), test 49/100 (CI 39-59%), +17. The last checkpoint (80) scored 29/100
# on the test seeds (-3).
# Session 18 resumed the rebuilt tiny_tokens run from step 8000 to its end (16,000; 35 min, the first 10 of
# them beside another job) as tiny_aux_cup's baseline: greedy test success 47/100 at steps 12000 and 16000,
# validation 40/100 at 16000. No GRPO run this session.
# Run 11 (session 19), planned before it ran: run 10's recipe and selection unchanged (lr 5e-5 constant,
# T 0.4, kl_coef 0.1, 8x8, loss_agg rollout, max_steps 330, 90 minutes; greedy evals every 5 iterations and
# at the last counted one on validation seeds 200000..200099, the best validation success selected, ties to
# the earliest, the start itself a candidate; its test success reported) with a new seed, 10, from a new
# start: tiny_aux_cup's run with the auxiliary target loss at step 9000 (tiny_tokens_aux_from8000; test
# 50/100, CI 40-60%, no_grasp 38, knocked_over 10; its test eval reused as the baseline). Why: in runs 1-10
# GRPO lowered no_grasp and never knocked_over; the auxiliary loss lowers both, and a start near 50% gives
# the most groups with mixed rewards. The target is +20 (70/100) on the test seeds; anything less is
# reported as measured.
#   scripts/bench_grpo.py --checkpoint data/experiments/tiny_aux_cup/tiny_tokens_aux_from8000/checkpoints/009000
#     --task pick_red_cup --out data/experiments/grpo_dart_cup/bench_aux9000_seed10 --minutes 90
#     --iterations 200 --groups 8 --group-size 8 --temperature 0.4 --lr 5e-5 --seed 10 --workers 2
#     --episodes 100 --eval-every 5 --val-seed 200000 --val-episodes 100 --set sim.image_size=64
#     --grpo-set loss_agg=rollout --grpo-set kl_coef=0.1 --grpo-set max_steps=330 --test selected
#     --baseline-eval data/experiments/tiny_aux_cup/tiny_tokens_aux_from8000/eval_009000
# Measured (run 11): the start 50/100 on the test seeds (CI 40-60%), 57/100 on validation. 84 iterations
# (6,384 rollouts) in 90.3 min, the stop heard at the limit; sampled success at T 0.4 0.54, 0.54, 0.50,
# 0.55, 0.57, 0.66, 0.60, 0.66 per 10 iterations and 0.61 over the last 4; KL to the start 0.023 at the end.
# Validation 38, 47, 28, 35, 63, 59, 49, 41, 53, 58, 60, 70, 73, 69, 61, 61/100 at iterations 5..80 and
# 33/100 at 84. Selected: iteration 65 (validation 73/100; finished 68 min into the run), test 73/100
# (CI 64-81%; no_grasp 19, knocked_over 6), +23: issue 6's +20 met under the rule fixed before the run.
# The last checkpoint (84) fell to 25/100 on the test seeds (no_grasp 63), so the selection carries the
# result. Plot: docs/img/grpo_run11_success_per_iteration.png.
name: grpo_dart_cup
root: data/experiments/grpo_dart_cup
stages:
  - train:
      policy: tiny
      policy.head: tokens
      dataset: data/experiments/tiny_dart_cup300/lerobot
      out: ${root}/tiny_tokens
      steps: 16000
      batch_size: 64
      val_episodes: 20
      val_every: 4000
      save_every: 4000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/tiny_tokens
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval/bc
  - grpo:
      checkpoint: ${root}/tiny_tokens
      task: pick_red_cup
      out: ${root}/grpo
      iterations: 30
      groups: 8
      group_size: 8
      temperature: 0.5
      loss_agg: rollout
      lr: 5.0e-05
      workers: 2
      sim.image_size: 64
      seed: 0
  - eval:
      checkpoint: ${root}/grpo
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      video: true
      video_episodes: 2
      out: ${root}/eval/grpo
