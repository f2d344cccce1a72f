modcad: 1
name: walkbot_flipped_legs
description: "The paper's Fig. 5a: a walkbot whose b-side legs are joined with a different offset, so they point up instead of down. It cannot stand."
parts:
  a: grasper
  b: flipped_grasper.yaml
connections:
- [a.palm.m2.right, b.palm.m2.right, 0]
- [a.palm.m1.right, b.palm.m3.right, 0]
- [a.palm.m3.right, b.palm.m1.right, 0]
root: a.palm.m2
state:
  a.f1.m1.tilt: -90deg
  a.f2.m1.tilt: -90deg
  b.f1.m1.tilt: -90deg
  b.f2.m1.tilt: -90deg
