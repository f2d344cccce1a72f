modcad: 1
name: walkbot_flipped_legs
description: "A walkbot whose second grasper (b) has its two fingers, its legs, joined half a turn round (offset 180° at b.palm.m1.left and b.palm.m3.left instead of 0°): each of b's legs is turned back to front about its own axis, so its hip module faces away from the a leg beside it, and the two hip connections that tie the halves together cannot close (their faces are 100 mm and 180° apart). Otherwise it is the library's walkbot, in its standing pose."
parts:
  a: grasper
  b: grasper
connections:
- [a.palm.m3.front, b.palm.m1.back, 0]
- [b.palm.m3.front, a.palm.m1.back, 0]
- [a.f1.m1.left, b.f2.m1.right, 0]
- [a.f2.m1.left, b.f1.m1.right, 0]
offsets:
  b.palm.m1.left: 180
  b.palm.m3.left: 180
root: a.palm.m2
rest: a.f1.m3.front
state:
  a.palm.m1.tilt: 90deg
  a.palm.m3.tilt: 90deg
  b.palm.m1.tilt: 90deg
  b.palm.m3.tilt: 90deg
  a.palm.m3.left: -90deg
  b.palm.m1.left: 180deg
  b.palm.m3.left: 90deg
  a.f1.m1.tilt: -0.401deg
  a.f1.m2.tilt: -13.663deg
  a.f1.m3.tilt: 14.064deg
  a.f2.m1.tilt: 5.625deg
  a.f2.m2.tilt: -18.511deg
  a.f2.m3.tilt: 12.886deg
  b.f2.m1.tilt: 9.936deg
  b.f2.m2.tilt: -19.873deg
  b.f2.m3.tilt: 9.936deg
  b.f1.m1.tilt: 12.886deg
  b.f1.m2.tilt: -18.511deg
  b.f1.m3.tilt: 5.625deg
