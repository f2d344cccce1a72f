modcad: 1
name: backhoe
description: Two cars joined end to end carry a puma at the front, its base in line with the front car's column and its arm raised (the base's tilt at 90°); the base's pan sweeps the arm.
parts:
  c1: car
  c2: car
  arm: puma
connections:
- [c1.column.m3.front, c2.column.m1.back, 0]
- [c2.column.m3.front, arm.base.back, 0]
root: c1.column.m2
state:
  arm.base.tilt: 90deg
behaviors:
  drive: parallel(c1.drive, c2.drive)
  turn: parallel(c1.turn_left, c2.turn_left)
  scan: arm.sweep
  square: series(drive, turn, drive, turn, drive, turn, drive, turn)
  patrol: parallel(scan, square)
  corner_scan: repeat(4, series(drive, turn, scan))
