modcad: 1
name: walkbot_legs_up
description: "The paper's Fig. 5a: a walkbot whose left grasper has its fingers on the wrong wheels, so its two legs point up instead of down. It stands on its two right legs and cannot stand."
parts:
  a: grasper
  b: flipped_grasper.yaml
connections:
- [a.palm.m3.front, b.palm.m1.back, 0]
- [b.palm.m3.front, a.palm.m1.back, 0]
root: a.palm.m2
rest: a.f1.m3.front
state:
  a.palm.m1.tilt: 90deg
  a.palm.m3.tilt: 90deg
  b.palm.m1.tilt: 90deg
  b.palm.m3.tilt: 90deg
  a.palm.m3.left: -90deg
  a.f1.m1.tilt: 0deg
  a.f2.m1.tilt: 0deg
  a.f1.m2.tilt: 0deg
  a.f2.m2.tilt: 0deg
  b.f1.m1.tilt: 0deg
  b.f2.m1.tilt: 0deg
  b.f1.m2.tilt: 0deg
  b.f2.m2.tilt: 0deg
