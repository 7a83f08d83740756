# randomized with the task object alone in the far band: it is drawn outside the inner +-10 cm square of its
# nominal spot (the band nominal never samples); the other objects, hues, lights and camera jitter are drawn as
# in randomized. For demonstrations aimed at the spots where the policies fail most (docs/results.md); not an
# evaluation condition.
defaults:
  - randomized_edge
  - _self_
name: randomized_target_edge
min_offset_objects: target
