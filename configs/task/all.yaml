# All five tasks. Episode i of a run uses tasks[i mod 5] (vla.sim.tasks.task_for_episode); an env
# reset without an explicit task uses tasks[seed mod 5].
name: all
kind: multi
object: ""
instruction: ""
tasks:
  - pick_red_cup
  - pick_blue_box
  - pick_green_bottle
  - move_cup_left
  - move_box_right
