# Held-out phrasings for paraphrase evaluation: none of these is a task's instruction or one of its
# `paraphrases` (configs/task/*.yaml), so a policy never sees them in training.
#   vla eval checkpoint=runs/act task=all instructions=heldout episodes=500 out=runs/eval/act_heldout
# Episode i of task t uses sentence (i // n_tasks) mod len(list) of t's list (n_tasks = 5 for task=all).
pick_red_cup:
  - grab the scarlet mug
  - lift up the red cup please
  - hold the red cup up in the air
  - pick up the cup that is red
pick_blue_box:
  - grab the blue cube and lift it
  - pick up the cube that is blue
  - raise the small blue block
  - lift up the blue box please
pick_green_bottle:
  - grab the green flask
  - pick up the bottle that is green
  - raise the green bottle up
  - lift up the green bottle please
move_cup_left:
  - push the red cup over to the left
  - move the red mug leftward
  - shift the cup toward the left side
  - take the cup and set it down further left
move_box_right:
  - push the blue box over to the right
  - move the blue cube rightward
  - shift the box toward the right side
  - take the box and set it down further right
