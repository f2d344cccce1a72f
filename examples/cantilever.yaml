modcad: 1
name: cantilever
description: "The paper's Fig. 5c: a base module lifts a six-module arm lying on the ground with its tilt joint."
parts:
  base: module
  arm1: chain3
  arm2: chain3
connections:
- [base.front, arm1.m1.back, 0]
- [arm1.m3.front, arm2.m1.back, 0]
root: base
behaviors:
  lift: set(base.tilt, 30deg, speed=20deg/s)
