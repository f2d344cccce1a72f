modcad: 1
name: puma
description: An arm in the manner of the PUMA robot, standing on its base's back plate. The base's pan turns the waist, its tilt is the shoulder; the chain3 above it gives an elbow (m1's tilt) and a wrist (m2's tilt), and m3 is the hand. It reaches forward by leaning the shoulder and folding the elbow back, keeping its weight over the base.
parts:
  base: module
  arm: chain3
connections:
- [base.front, arm.m1.back, 0]
root: base
rest: base.back
behaviors:
  reach: parallel(set(base.tilt, 18deg, speed=18.0deg/s), set(arm.m1.tilt, -12deg, speed=12.0deg/s), set(arm.m2.tilt, -6deg, speed=6.0deg/s))
  lift: parallel(set(base.tilt, 0deg), set(arm.m1.tilt, 0deg), set(arm.m2.tilt, 0deg))
  sweep: series(set(base.pan, 60deg), set(base.pan, -60deg), set(base.pan, 0deg))
