# Pick up the red cup: success = the cup's lowest point >= 5 cm above the table top, touching the right
# hand and not the table, for 0.5 s.
name: pick_red_cup
kind: pick
object: cup
direction: null
instruction: pick up the red cup
paraphrases:
  - grab the red cup
  - lift the red cup off the table
  - take the red cup
  - pick the red mug up
  - could you pick up the red cup
  - raise the red cup
  - get the red cup for me
max_seconds: 14.0
