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
behaviors:
  stand: parallel(set(a.f1.m1.tilt, -90deg), set(a.f2.m1.tilt, -90deg), set(b.f1.m1.tilt, -90deg), set(b.f2.m1.tilt, -90deg), a.release, b.release)
  step_front_left: series(set(a.f2.m1.tilt, -70deg), a.open2, set(a.f2.m1.tilt, -90deg))
  step_rear_right: series(set(b.f2.m1.tilt, -70deg), b.close2, set(b.f2.m1.tilt, -90deg))
  step_front_right: series(set(b.f1.m1.tilt, -70deg), b.open1, set(b.f1.m1.tilt, -90deg))
  step_rear_left: series(set(a.f1.m1.tilt, -70deg), a.close1, set(a.f1.m1.tilt, -90deg))
  push: parallel(a.release, b.release)
  step: series(step_front_left, step_rear_right, step_front_right, step_rear_left)
  walk: repeat(3, series(step, push))
