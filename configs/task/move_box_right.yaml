# Move the box to the right (-y, the robot's right): success = the box displaced >= 10 cm to the right,
# upright (tilt < 15 deg), resting on the table, not touched by the hand, for 0.5 s.
name: move_box_right
kind: move
object: box
direction: right
instruction: move the box to the right
paraphrases:
  - shift the box to the right
  - slide the blue box rightward
  - put the box a bit further right
  - move the blue cube over to the right side
  - carry the box to your right
  - place the box to the right
max_seconds: 18.0
