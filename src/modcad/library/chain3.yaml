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
