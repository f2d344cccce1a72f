modcad: 1
name: backhoe
description: Two cars joined end to end carry a puma arm at the front.
parts:
  c1: car
  c2: car
  arm: puma
connections:
- [c1.column.m3.front, c2.column.m1.back, 0]
- [c2.column.m3.front, arm.base.back, 0]
root: c1.column.m2
