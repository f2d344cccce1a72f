modcad: 1
name: centaur
description: 'The paper''s centaur: a walkbot, a grasper and two modules. The two modules stand on the walkbot''s right side, on the corners above its right legs, and carry the grasper''s palm across their tops, so the load comes straight down onto the legs; the grasper''s fingers rise from the palm''s ends and bend into hooks. It picks a box up at its right side (examples/scenes/box_beside.yaml), swings it up over its back, where its weight sits over the middle of the four feet, and walks with it (pick_and_carry): the walk is its body''s, the grasp its grasper''s.'
parts:
  body: walkbot
  back: module
  front: module
  arm: grasper
connections:
- [body.a.palm.m1.right, back.back, 180]
- [body.a.palm.m3.right, front.back, 90]
- [back.front, arm.palm.m1.right, 90]
- [front.front, arm.palm.m3.right, 90]
root: body.a.palm.m2
rest: body.a.f1.m3.front
state:
  arm.f1.m1.tilt: -90deg
  arm.f2.m1.tilt: -90deg
behaviors:
  walk: body.walk
  grasp: arm.grasp
  release: arm.release
  reach: parallel(set(arm.f1.m1.tilt, 90deg, speed=45deg/s), set(arm.f2.m1.tilt, 90deg, speed=45deg/s))
  stow: parallel(set(arm.f1.m1.tilt, -90deg, speed=45deg/s), set(arm.f2.m1.tilt, -90deg, speed=45deg/s))
  pick_up: series(arm.open, reach, grasp, carry(50g, arm.f1.m3, arm.f2.m3), stow)
  pick_and_carry: series(pick_up, walk)
  put_down: series(reach, drop(arm.f1.m3, arm.f2.m3), release, stow)
