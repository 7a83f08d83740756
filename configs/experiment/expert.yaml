# @package _global_
# The analytic expert through vla eval (issue 5's upper bound): 100 episodes per task and condition on
# eval seeds 100000.. (disjoint from every collect). No cameras: the expert reads the simulator state.
#   vla pipeline experiment=expert
name: expert
root: data/experiments/expert
stages:
  - eval:
      checkpoint: expert
      task: all
      condition: nominal
      episodes: 500
      seed: 100000
      workers: 2
      sim.cameras: []
      out: ${root}/eval/nominal
  - eval:
      checkpoint: expert
      task: all
      condition: randomized
      episodes: 500
      seed: 100000
      workers: 2
      sim.cameras: []
      out: ${root}/eval/randomized
