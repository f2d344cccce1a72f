modcad: 1
name: chain3
description: Three modules in a row, each front face joined to the next back face.
parts:
  m1: module
  m2: module
  m3: module
connections:
- [m1.front, m2.back, 0]
- [m2.front, m3.back, 0]
root: m2
behaviors:
  drive: parallel(m1.drive, m2.drive, m3.drive)
  turn_left: parallel(m1.turn_left, m2.turn_left, m3.turn_left)
  turn_right: parallel(m1.turn_right, m2.turn_right, m3.turn_right)
