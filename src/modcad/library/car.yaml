modcad: 1
name: car
description: A three-module steering column with a wheel module on each side of both ends; every wheel disc turns together, so the wheel modules roll without turning their bodies.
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
  drive: parallel(column.drive, fl.drive, fr.drive, rl.drive, rr.drive)
  turn_left: parallel(column.turn_left, fl.backward, rl.backward, fr.forward, rr.forward)
  turn_right: parallel(column.turn_right, fl.forward, rl.forward, fr.backward, rr.backward)
  square: series(drive, turn_left, drive, turn_left, drive, turn_left, drive, turn_left)
