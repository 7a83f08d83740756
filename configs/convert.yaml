# vla convert: HDF5 episodes -> LeRobot v3 dataset.
#   vla convert raw=data/collect/demo out=data/lerobot/demo repo_id=local/demo
#   vla convert 'raw=[data/collect/s0,data/collect/s1]' out=... images=png include_failed=true
defaults:
  - convert_schema
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

hydra:
  run: {dir: .}
  output_subdir: null
  job: {name: convert, chdir: false}
