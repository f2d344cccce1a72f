modcad: 1
name: centaur
description: A walkbot with a two-module torso rising from its front and a grasper on top as arms reaching forward.
parts:
  body: walkbot
  t1: module
  t2: module
  g: grasper
connections:
- [body.a.palm.m3.front, t1.back, 0]
- [t1.front, t2.back, 0]
- [t2.front, g.palm.m1.back, 180]
root: body.a.palm.m2
state:
  body.a.palm.m3.tilt: 90deg
behaviors:
  walk: body.walk
  grasp: g.grasp
  lift: set(t2.tilt, 20deg)
  pick_and_carry: series(grasp, lift, walk, g.release)
