modcad: 1
name: centaur
description: 'A walkbot with a two-module torso (waist and chest) rising from its front, leaning back, and a two-module arm on each side of the chest, forearms pointing forward. The shoulders are the chest''s wheels, the elbows close the forearms on a box 12 cm wide (examples/scenes/box_on_table.yaml), and the front palm module''s pan turns the torso: pick_and_carry takes the box off the table and carries it round over the centaur''s back; put_back returns it. The arms move slowly, since the front-left hip connector carries 70% of its limit standing. The centaur is too heavy for the walkbot''s gait: on three feet its front hip connectors would be sheared past their limit (modcad verify centaur -b body.walk).'
parts:
  body: walkbot
  waist: module
  chest: module
  upper_left: module
  fore_left: module
  upper_right: module
  fore_right: module
connections:
- [body.a.palm.m3.front, waist.back, 0]
- [waist.front, chest.back, 0]
- [chest.left, upper_left.back, 0]
- [upper_left.front, fore_left.back, 0]
- [chest.right, upper_right.back, 0]
- [upper_right.front, fore_right.back, 0]
root: body.a.palm.m2
state:
  body.a.palm.m3.tilt: 90deg
  waist.tilt: 25deg
  chest.left: -25deg
  chest.right: -25deg
  upper_left.tilt: -75deg
  upper_right.tilt: -75deg
behaviors:
  hold: parallel(set(upper_left.tilt, -90deg, speed=30deg/s), set(upper_right.tilt, -90deg, speed=30deg/s))
  lift: parallel(set(chest.left, -15deg, speed=15deg/s), set(chest.right, -15deg, speed=15deg/s))
  turn_back: set(body.a.palm.m3.pan, 180deg, speed=45deg/s)
  turn_front: set(body.a.palm.m3.pan, 0deg, speed=45deg/s)
  lower: parallel(set(chest.left, -25deg, speed=30deg/s), set(chest.right, -25deg, speed=30deg/s))
  release: parallel(set(upper_left.tilt, -75deg, speed=30deg/s), set(upper_right.tilt, -75deg, speed=30deg/s))
  grasp: series(hold, lift)
  pick_and_carry: series(grasp, turn_back)
  put_back: series(turn_front, lower, release)
