# randomized's far spots only: every object is drawn outside the inner +-10 cm square of its nominal spot
# (the band nominal never samples), with randomized's hues, lights and camera jitter. For demonstrations
# aimed at the spots where the policies fail most (docs/results.md); not an evaluation condition.
defaults:
  - randomized
  - _self_
name: randomized_edge
min_offset: 0.10
