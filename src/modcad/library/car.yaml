modcad: 1
name: car
description: A three-module steering column with a wheel module on each side of both ends.
parts:
  column: chain3
  fl: module
  fr: module
  rl: module
  rr: module
connections:
- [column.m3.left, fl.right, 0]
- [column.m3.right, fr.left, 0]
- [column.m1.left, rl.right, 0]
- [column.m1.right, rr.left, 0]
root: column.m2
behaviors:
  drive: column.drive
  turn_left: column.turn_left
  turn_right: column.turn_right
  square: series(drive, turn_left, drive, turn_left, drive, turn_left, drive, turn_left)
