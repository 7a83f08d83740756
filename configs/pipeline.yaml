# vla pipeline: run an experiment of configs/experiment/ stage by stage, reusing finished stages.
#   vla pipeline experiment=demo                 (make demo)
#   vla pipeline experiment=act_cpu only=[eval]  (just its eval stages)
#   vla pipeline experiment=act_cpu seed=1       (a replicate: every stage's seed + 1)
#   vla pipeline experiment=act_cpu dry_run=true (print the commands)
#   vla pipeline experiment=act_film_multi300_more run_needs=false (skip the experiments it needs: its datasets)
defaults:
  - pipeline_schema
  - experiment: demo
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

hydra:
  run: {dir: .}
  output_subdir: null
  job: {name: pipeline, chdir: false}
