# Pick up the green bottle: success = the bottle's lowest point >= 5 cm above the table top, touching the
# right hand and not the table, for 0.5 s.
name: pick_green_bottle
kind: pick
object: bottle
direction: null
instruction: pick up the green bottle
paraphrases:
  - grab the green bottle
  - lift the green bottle off the table
  - take the green bottle
  - pick the green bottle up
  - could you lift the green bottle
  - get me the green bottle
max_seconds: 14.0
