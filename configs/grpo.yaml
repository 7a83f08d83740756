# vla grpo: GRPO fine-tuning of a token policy on task success (vla.stages.grpo, vla.train.grpo).
#   vla grpo checkpoint=runs/token task=pick_red_cup out=runs/grpo/cup iterations=20 groups=8 group_size=8 seed=0 workers=2
#   vla grpo checkpoint=runs/token task=pick_red_cup out=runs/grpo/cup iterations=30 resume=true   (continue)
#   vla eval checkpoint=runs/grpo/cup task=pick_red_cup episodes=100 out=runs/eval/grpo_cup         (eval the result)
# Env seeds of GRPO groups are >= 1,000,000 (vla.train.grpo.group_seed): disjoint from eval's default 100000+i.
defaults:
  - grpo_schema
  - task: pick_red_cup
  - robot: g1_fixed
  - condition: nominal
  - executor: receding
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

checkpoint: ""
out: runs/grpo/${task.name}
overwrite: false
resume: false
seed: 0
iterations: 10
groups: 8
group_size: 8
group_budget: null
temperature: 1.0
eps: 1.0e-06
clip_low: 0.2
clip_high: 0.28
kl_coef: 0.0
epochs: 2
minibatch_size: 64
lr: 2.0e-05
lr_decay_iterations: null
lr_min_ratio: 0.0
weight_decay: 0.0
max_grad_norm: 1.0
max_steps: null
workers: 1
threads: 1
device: cpu

hydra:
  run: {dir: .}
  sweep: {dir: "${oc.env:TMPDIR,/tmp}/vla-multirun/grpo/${now:%Y-%m-%d_%H-%M-%S}", subdir: "${hydra.job.num}"}
  output_subdir: null
  job: {name: grpo, chdir: false}
