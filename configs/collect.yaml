# vla collect: expert demonstrations as HDF5 episodes (vla.stages.collect).
#   vla collect task=all episodes=250 seed=0 out=data/episodes workers=2
#   vla collect -m shard=0,1 shards=2 task=all episodes=250 out=data/episodes   (Hydra multirun shards)
#   vla collect task=pick_red_cup episodes=300 noise.std=0.05 out=data/dart   (DART noise: vla.rollout.noise)
#   vla collect task=all episodes=300 driver.checkpoint=<run dir> out=data/dagger   (DAgger: a trained
#     policy drives until a handover time, driver.handover=[lo,hi] s, the expert labels every step)
# Episode i uses seed seed+i and, for task=all, the (i mod 5)-th task of configs/task/all.yaml.
defaults:
  - collect_schema
  - task: all
  - robot: g1_fixed
  - condition: nominal
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

episodes: 10
seed: 0
out: data/episodes
workers: 1
overwrite: false
shard: 0
shards: 1

hydra:
  run: {dir: .}
  output_subdir: null
  job: {name: collect, chdir: false}
