modcad: 1
name: cantilever
description: "The paper's Fig. 5c: a car lifts a six-module arm, lying on the ground in front of it, with the tilt joint of its front column module."
parts:
  base: car
  arm1: chain3
  arm2: chain3
connections:
- [base.column.m3.front, arm1.m1.back, 0]
- [arm1.m3.front, arm2.m1.back, 0]
root: base.column.m2
behaviors:
  lift: set(base.column.m3.tilt, 30deg, speed=20deg/s)
