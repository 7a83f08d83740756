# vla render: images of a reset scene. `vla render task=pick_blue_box seed=3 out=data/render/box.png`
defaults:
  - render_schema
  - task: pick_red_cup
  - robot: g1_fixed
  - condition: nominal
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

seed: 0
out: data/render/${task.name}_seed${seed}.png

hydra:
  run: {dir: .}
  output_subdir: null
  job: {name: render, chdir: false}
