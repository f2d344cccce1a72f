modcad: 1
name: puma
description: An arm in the manner of the PUMA robot, a base module that turns the waist and a chain3 of shoulder, elbow and wrist, leaning back over a foot module behind the base (a single module would stand on its two wheels, a line, and roll over).
parts:
  base: module
  foot: module
  arm: chain3
connections:
- [base.front, arm.m1.back, 0]
- [base.back, foot.front, 0]
root: base
state:
  base.tilt: 90deg
  arm.m1.tilt: 15deg
behaviors:
  reach: parallel(set(arm.m1.tilt, 45deg), set(arm.m2.tilt, -90deg))
  lift: parallel(set(arm.m1.tilt, 15deg), set(arm.m2.tilt, 0deg))
  sweep: series(set(base.pan, 60deg), set(base.pan, -60deg), set(base.pan, 0deg))
