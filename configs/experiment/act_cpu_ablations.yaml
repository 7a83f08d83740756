# @package _global_
# Ablations of the act_cpu policy (issue 5): chunk execution (receding r in {1, 5, 10} against ensemble
# m in {0.01, 0.1}) and int8 dynamic quantization against fp32. Receding r=10 (open-loop chunks, the
# default) is act_cpu's own eval/nominal, on the same seeds.
# Needs act_cpu's checkpoint:  vla pipeline experiment=act_cpu only=[collect,convert,train]
#   vla pipeline experiment=act_cpu_ablations            (100 episodes per task and variant)
# The language-encoder ablation (hash against minilm on held-out paraphrases) trains a second policy:
# experiment act_cpu_hash.
name: act_cpu_ablations
root: data/experiments/act_cpu_ablations
stages:
  - eval:
      checkpoint: data/experiments/act_cpu/act
      task: all
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: receding
      executor.replan_interval: 1
      out: ${root}/receding_r1
  - eval:
      checkpoint: data/experiments/act_cpu/act
      task: all
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: receding
      executor.replan_interval: 5
      out: ${root}/receding_r5
  - eval:
      checkpoint: data/experiments/act_cpu/act
      task: all
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.01
      out: ${root}/ensemble_m0.01
  - eval:
      checkpoint: data/experiments/act_cpu/act
      task: all
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      executor: ensemble
      executor.m: 0.1
      out: ${root}/ensemble_m0.1
  - eval:
      checkpoint: data/experiments/act_cpu/act
      task: all
      episodes: 500
      seed: 100000
      workers: 2
      sim.image_size: 64
      quantize: int8
      out: ${root}/int8
