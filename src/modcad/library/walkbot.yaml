modcad: 1
name: walkbot
description: Two graspers joined palm to palm; the palms make the body and the four fingers become legs.
parts:
  a: grasper
  b: grasper
connections:
- [a.palm.m2.right, b.palm.m2.right, 0]
root: a.palm.m2
state:
  a.f1.m1.tilt: -90deg
  a.f2.m1.tilt: -90deg
  b.f1.m1.tilt: -90deg
  b.f2.m1.tilt: -90deg
