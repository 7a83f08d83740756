# Shards of a multirun as SLURM jobs through submitit (one job per shard); set partition and account:
#   vla eval -m hydra/launcher=slurm hydra.launcher.partition=cpu shard='range(0,8)' shards=8 \
#     checkpoint=runs/act episodes=1000 workers=8 out='runs/eval/act_s${shard}'
defaults:
  - submitit_slurm

timeout_min: 240
nodes: 1
tasks_per_node: 1
cpus_per_task: 8
mem_gb: 32
partition: null
account: null
array_parallelism: 64
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
