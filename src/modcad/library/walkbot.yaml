modcad: 1
name: walkbot
description: 'Two graspers joined palm to palm at all three palm modules (a rigid body); the four fingers become legs. It walks by crawling: one foot in the air at a time, the centre of mass first shifted into the triangle of the other three; stance feet move only together, the ankles keeping them level, so they never drag against each other. Each stride moves the body 0.15 m × (sin 11° + sin 5°) ≈ 4.2 cm over its feet.'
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
  shift_forward: parallel(set(a.f2.m2.tilt, -5deg, speed=124deg/s), set(a.f2.m3.tilt, 5deg, speed=124deg/s), set(a.f1.m2.tilt, -5deg, speed=124deg/s), set(a.f1.m3.tilt, 5deg, speed=124deg/s), set(b.f1.m2.tilt, 5deg, speed=124deg/s), set(b.f1.m3.tilt, -5deg, speed=124deg/s), set(b.f2.m2.tilt, 5deg, speed=124deg/s), set(b.f2.m3.tilt, -5deg, speed=124deg/s))
  step_rear_left: series(parallel(set(a.palm.m1.left, 40deg, speed=86deg/s), set(a.f1.m2.tilt, -63deg, speed=124deg/s), set(a.f1.m3.tilt, 22deg, speed=36deg/s)), parallel(set(a.palm.m1.left, 0deg, speed=67deg/s), set(a.f1.m2.tilt, 11deg, speed=124deg/s), set(a.f1.m3.tilt, -11deg, speed=55deg/s)))
  step_front_left: series(parallel(set(a.palm.m3.left, 40deg, speed=86deg/s), set(a.f2.m2.tilt, -63deg, speed=124deg/s), set(a.f2.m3.tilt, 22deg, speed=36deg/s)), parallel(set(a.palm.m3.left, 0deg, speed=67deg/s), set(a.f2.m2.tilt, 11deg, speed=124deg/s), set(a.f2.m3.tilt, -11deg, speed=55deg/s)))
  push: parallel(set(a.f1.m2.tilt, 3deg, speed=124deg/s), set(a.f1.m3.tilt, -3deg, speed=124deg/s), set(a.f2.m2.tilt, 3deg, speed=124deg/s), set(a.f2.m3.tilt, -3deg, speed=124deg/s), set(b.f2.m2.tilt, 13deg, speed=124deg/s), set(b.f2.m3.tilt, -13deg, speed=124deg/s), set(b.f1.m2.tilt, 13deg, speed=124deg/s), set(b.f1.m3.tilt, -13deg, speed=124deg/s))
  step_rear_right: series(parallel(set(b.palm.m3.left, -38deg, speed=94deg/s), set(b.f2.m2.tilt, 63deg, speed=124deg/s), set(b.f2.m3.tilt, -25deg, speed=30deg/s)), parallel(set(b.palm.m3.left, 0deg, speed=64deg/s), set(b.f2.m2.tilt, -11deg, speed=124deg/s), set(b.f2.m3.tilt, 11deg, speed=60deg/s)))
  step_front_right: series(parallel(set(b.palm.m1.left, -38deg, speed=94deg/s), set(b.f1.m2.tilt, 63deg, speed=124deg/s), set(b.f1.m3.tilt, -25deg, speed=30deg/s)), parallel(set(b.palm.m1.left, 0deg, speed=64deg/s), set(b.f1.m2.tilt, -11deg, speed=124deg/s), set(b.f1.m3.tilt, 11deg, speed=60deg/s)))
  home: parallel(set(a.f2.m2.tilt, 0deg, speed=34deg/s), set(a.f2.m3.tilt, 0deg, speed=34deg/s), set(a.f1.m2.tilt, 0deg, speed=34deg/s), set(a.f1.m3.tilt, 0deg, speed=34deg/s), set(b.f1.m2.tilt, 0deg, speed=124deg/s), set(b.f1.m3.tilt, 0deg, speed=124deg/s), set(b.f2.m2.tilt, 0deg, speed=124deg/s), set(b.f2.m3.tilt, 0deg, speed=124deg/s))
  stride: series(shift_forward, step_rear_left, step_front_left, push, step_rear_right, step_front_right, home)
  walk: series(repeat(3, stride), stand)
