modcad: 1
name: flipped_grasper
description: A grasper whose two fingers are joined with a 180° offset, so they hang the other way.
parts:
  palm: chain3
  f1: chain3
  f2: chain3
connections:
- [palm.m1.left, f1.m1.back, 180]
- [palm.m3.left, f2.m1.back, 180]
root: palm.m2
state:
  f1.m1.tilt: 90deg
  f2.m1.tilt: 90deg
  f1.m1.pan: 90deg
  f2.m1.pan: 90deg
