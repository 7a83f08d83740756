# Move the cup to the left (+y, the robot's left): success = the cup displaced >= 10 cm to the left,
# upright (tilt < 15 deg), resting on the table, not touched by the hand, for 0.5 s.
name: move_cup_left
kind: move
object: cup
direction: left
instruction: move the cup to the left
paraphrases:
  - shift the cup to the left
  - slide the red cup leftward
  - put the cup a bit further left
  - move the red cup over to the left side
  - carry the cup to your left
  - place the cup to the left
max_seconds: 18.0
