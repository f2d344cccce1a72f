modcad: 1
name: centaur
description: A walkbot with a two-module torso rising from its front; a grasper on top is the shoulders and two arms, bent forward at the elbows.
parts:
  body: walkbot
  t1: module
  t2: module
  g: grasper
connections:
- [body.a.palm.m3.front, t1.back, 0]
- [t1.front, t2.back, 0]
- [t2.front, g.palm.m2.left, 0]
root: body.a.palm.m2
state:
  body.a.palm.m3.tilt: 90deg
  g.f1.m1.tilt: 0deg
  g.f2.m1.tilt: 0deg
  g.f1.m1.pan: 0deg
  g.f2.m1.pan: 0deg
  g.f1.m2.tilt: -90deg
  g.f2.m2.tilt: -90deg
behaviors:
  walk: body.walk
  reach: parallel(set(g.f1.m2.tilt, -78deg), set(g.f2.m2.tilt, -78deg))
  hold: parallel(set(g.f1.m3.tilt, 30deg), set(g.f2.m3.tilt, 30deg))
  grasp: series(reach, hold)
  lift: parallel(set(g.f1.m2.tilt, -90deg), set(g.f2.m2.tilt, -90deg))
  release: parallel(set(g.f1.m3.tilt, 0deg), set(g.f2.m3.tilt, 0deg))
  pick_and_carry: series(grasp, lift, walk, release)
