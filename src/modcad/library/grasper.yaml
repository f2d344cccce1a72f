modcad: 1
name: grasper
description: A palm of three modules lying on its wheels, with a finger of three modules rising from each end and bent into a hook (up, across, down) whose tip comes down beside the palm. The pan at the top of each finger turns the rest of the hook about the finger's crossbar, so the two tips swing toward each other (close) or apart (open) whichever way the hooks point.
parts:
  palm: chain3
  f1: chain3
  f2: chain3
connections:
- [palm.m1.left, f1.m1.back, 0]
- [palm.m3.left, f2.m1.back, 0]
root: palm.m2
rest: palm.m2.right
state:
  f1.m1.tilt: 90deg
  f2.m1.tilt: 90deg
  f1.m2.tilt: 90deg
  f2.m2.tilt: 90deg
behaviors:
  open: parallel(set(f1.m1.pan, -4deg, speed=30deg/s), set(f2.m1.pan, 4deg, speed=30deg/s))
  close: parallel(set(f1.m1.pan, 3deg, speed=20deg/s), set(f2.m1.pan, -3deg, speed=20deg/s))
  release: parallel(set(f1.m1.pan, 0deg, speed=30deg/s), set(f2.m1.pan, 0deg, speed=30deg/s))
  grasp: series(open, close)
