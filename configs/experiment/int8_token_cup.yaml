# @package _global_
# Issue 7's int8 check on a trained policy: the transformer token policy (policy=token, hash language)
# behavior-cloned on the 300 DART cup demos of tiny_dart_cup300, then greedy evals of the same checkpoint in
# float32 and with dynamic int8 (quantize=int8) on the same 100 seeds.
#   vla pipeline experiment=tiny_dart_cup300 only=[collect,convert]   (the shared dataset, if not there yet)
#   vla pipeline experiment=int8_token_cup
# Measured (session 7, 2-core CPU): 6000 updates in 26 min; fp32 8/100 (CI 4-15%). int8 with one weight
# scale per tensor: 4/100, in-eval inference p50 6.7 ms against 10.6 (1.59x, 2 workers); with one scale per
# output channel (vla.policies.quantize, now the default): 7/100, p50 7.5 and 7.1 ms in two runs against 10.6
# and 10.4 (1.41x, 1.46x). Batch-1 latency on one thread alone (scripts/bench_policies.py --policies token
# --sizes 64 --threads 1): 7.91 -> 4.98 ms per tensor (1.59x), 7.90 -> 5.02 ms per channel (1.57x).
# Session 8: this checkpoint alone (scripts/bench_policies.py --checkpoint data/experiments/int8_token/token
# --threads 1 --iters 500): 8.24 -> 5.14 ms (1.60x). Evals with workers=1: p50 10.88 -> 7.63 ms and 11.73 ->
# 7.99 ms (1.43x, 1.47x), the same 8 and 7 successes.
# Session 9 (another machine; the episode loop now renders only the observations the policy reads), a
# 300-update token checkpoint, evals with workers=1 threads=1: p50 12.23 -> 9.07 ms (1.35x); the int8 calls
# slow from 8.5 ms in the first episodes to 9.7+ ms in the last (float32 flat at 11.4-12.6 ms).
# Session 10, the same machine and checkpoint, side by side (scripts/bench_int8_eval.py --checkpoint
# data/experiments/int8_token/token_short --episodes 100 --blocks 4 --set sim.image_size=64: the precisions
# take turns over 4 eval shards): p50 13.58 -> 9.23 ms (1.47x; 1.40-1.52x per shard), p95 16.00 -> 12.65 ms.
# Single int8 evals of 30 episodes there had per-episode medians of 9 or 14 ms at random, and an hour later
# an 8-episode rerun of that script gave 1.01x (int8 13-17 ms in eval, 8.4 ms alone): unexplained slow mode.
# Session 11 (the same machine as session 10; this checkpoint retrained, 6000 updates in 50 min): vla eval
# now runs the traced, frozen graph (jit=true, vla.policies.graph); side by side over 10 eval shards
# (scripts/bench_int8_eval.py --checkpoint data/experiments/int8_token/token --episodes 100 --blocks 10
# --set sim.image_size=64): all-Linear int8 p50 11.87 -> 5.77 ms (2.06x) but 2/100 against 6/100; with
# the state projection and the first encoder attention kept float32 (the default since): 11.76 -> 6.03 ms
# (1.95x), 7/100 against 6/100, and on 200 more seeds (--seed 100100 --episodes 200) 11.71 -> 5.97 ms (1.96x),
# 5/200 against 6/200. Eagerly (--set jit=false, 40 episodes, all-Linear int8): 14.05 -> 9.38 ms (1.50x).
name: int8_token_cup
root: data/experiments/int8_token
stages:
  - train:
      policy: token
      dataset: data/experiments/tiny_dart_cup300/lerobot
      out: ${root}/token
      steps: 6000
      batch_size: 32
      val_episodes: 20
      val_every: 1000
      save_every: 1000
      threads: 2
      seed: 0
  - eval:
      checkpoint: ${root}/token
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      out: ${root}/eval_none
  - eval:
      checkpoint: ${root}/token
      task: pick_red_cup
      episodes: 100
      seed: 100000
      workers: 2
      sim.image_size: 64
      quantize: int8
      out: ${root}/eval_int8
