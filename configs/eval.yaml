# vla eval: closed-loop success of a checkpoint or the expert (vla.stages.eval).
#   vla eval checkpoint=expert task=all episodes=50 seed=100000 out=runs/eval/expert workers=2
#   vla eval checkpoint=runs/act task=all episodes=500 condition=randomized executor=ensemble executor.m=0.1 out=runs/eval/act_rand
#   vla eval checkpoint=runs/act task=pick_red_cup instruction="grab the scarlet mug" out=runs/eval/para
#   vla eval checkpoint=runs/act quantize=int8 video=true video_episodes=2 out=runs/eval/act_int8
#   vla eval checkpoint=<lerobot-train output_dir> policy_format=lerobot out=runs/eval/lerobot_act
#   vla eval -m shard=0,1 shards=2 checkpoint=runs/act episodes=500 out='runs/eval/act_s${shard}'   (Hydra multirun shards)
#   vla eval merge=[runs/eval/act_s0,runs/eval/act_s1] out=runs/eval/act     (or merge=[runs/eval/act_s*]: one metrics.json)
# Episode i uses seed seed+i and, for task=all, the (i mod 5)-th task of configs/task/all.yaml (as collect).
defaults:
  - eval_schema
  - task: all
  - robot: g1_fixed
  - condition: nominal
  - executor: receding
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

checkpoint: expert
policy_format: vla
episodes: 10
seed: 100000
out: runs/eval/${task.name}
overwrite: false
instruction: null
instructions: ""        # held-out sentences per task: a name in configs/paraphrases/ (e.g. heldout) or a file
workers: 1
threads: 1
device: cpu
video: false
video_episodes: 1
quantize: none
jit: true              # our checkpoints as a traced, frozen TorchScript graph (same chunks, less overhead)
shard: 0
shards: 1
merge: []

hydra:
  run: {dir: .}
  # multirun bookkeeping (multirun.yaml) goes to the temp dir, not into the working tree
  sweep: {dir: "${oc.env:TMPDIR,/tmp}/vla-multirun/eval/${now:%Y-%m-%d_%H-%M-%S}", subdir: "${hydra.job.num}"}
  output_subdir: null
  job: {name: eval, chdir: false}
