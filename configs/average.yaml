# vla average: one checkpoint from several (a uniform mean along one run, or WiSE-FT of a start and its fine-tune).
#   vla average 'checkpoints=[runs/act/checkpoints/009000,runs/act/checkpoints/013500]' out=runs/act_avg
#   vla average 'checkpoints=[runs/start,runs/finetune]' 'weights=[0.5,0.5]' out=runs/wise
defaults:
  - average_schema
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

hydra:
  run: {dir: .}
  output_subdir: null
  job: {name: average, chdir: false}
