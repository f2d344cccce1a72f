modcad: 1
name: grasper
description: A palm of three modules with a finger of three modules rising from each end.
parts:
  palm: chain3
  f1: chain3
  f2: chain3
connections:
- [palm.m1.left, f1.m1.back, 0]
- [palm.m3.left, f2.m1.back, 0]
root: palm.m2
state:
  f1.m1.tilt: 90deg
  f2.m1.tilt: 90deg
  f1.m1.pan: 90deg
  f2.m1.pan: 90deg
behaviors:
  open1: set(f1.m2.tilt, -15deg)
  close1: set(f1.m2.tilt, 15deg)
  relax1: set(f1.m2.tilt, 0deg)
  open2: set(f2.m2.tilt, 15deg)
  close2: set(f2.m2.tilt, -15deg)
  relax2: set(f2.m2.tilt, 0deg)
  open: parallel(open1, open2)
  close: parallel(close1, close2)
  release: parallel(relax1, relax2)
  grasp: series(open, close)
