modcad: 1
name: walkbot
description: Two graspers joined palm to palm at all three palm modules (a rigid body); the four fingers become legs.
parts:
  a: grasper
  b: grasper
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
behaviors:
  stand: parallel(set(a.f1.m1.tilt, -90deg), set(a.f2.m1.tilt, -90deg), set(b.f1.m1.tilt, -90deg), set(b.f2.m1.tilt, -90deg), a.release, b.release, feet_level)
  feet_level: parallel(set(a.f1.m3.tilt, 0deg), set(a.f2.m3.tilt, 0deg), set(b.f1.m3.tilt, 0deg), set(b.f2.m3.tilt, 0deg))
  ready: parallel(a.open1, set(a.f1.m3.tilt, 15deg), a.close2, set(a.f2.m3.tilt, 15deg), b.close1, set(b.f1.m3.tilt, -15deg), b.open2, set(b.f2.m3.tilt, -15deg))
  step_front_left: series(set(a.f2.m1.tilt, -65deg), parallel(a.open2, set(a.f2.m3.tilt, -15deg)), set(a.f2.m1.tilt, -90deg))
  step_rear_right: series(set(b.f2.m1.tilt, -65deg), parallel(b.close2, set(b.f2.m3.tilt, 15deg)), set(b.f2.m1.tilt, -90deg))
  step_front_right: series(set(b.f1.m1.tilt, -65deg), parallel(b.open1, set(b.f1.m3.tilt, 15deg)), set(b.f1.m1.tilt, -90deg))
  step_rear_left: series(set(a.f1.m1.tilt, -65deg), parallel(a.close1, set(a.f1.m3.tilt, -15deg)), set(a.f1.m1.tilt, -90deg))
  push: ready
  step: series(ready, step_front_left, step_rear_right, step_front_right, step_rear_left, push)
  walk: series(repeat(3, step), stand)
