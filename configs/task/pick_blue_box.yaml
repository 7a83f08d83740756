# Pick up the blue box: success = the box's lowest point >= 5 cm above the table top, touching the right
# hand and not the table, for 0.5 s.
name: pick_blue_box
kind: pick
object: box
direction: null
instruction: pick up the blue box
paraphrases:
  - grab the blue box
  - lift the blue cube
  - take the blue block off the table
  - pick the blue box up
  - please pick up the small blue box
  - raise the blue cube
max_seconds: 14.0
