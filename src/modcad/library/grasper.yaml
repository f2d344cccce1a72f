modcad: 1
name: grasper
description: A palm of three modules with a finger of three modules rising from each end.
parts:
  palm: chain3
  f1: chain3
  f2: chain3
connections:
- [palm.m1.left, f1.m1.back, 0]
- [palm.m3.left, f2.m1.back, 0]
root: palm.m2
state:
  f1.m1.tilt: 90deg
  f2.m1.tilt: 90deg
  f1.m1.pan: 90deg
  f2.m1.pan: 90deg
