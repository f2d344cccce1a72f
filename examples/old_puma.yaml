modcad: 1
name: old_puma
description: "The 4-module PUMA standing on its base's wheels (not on its back plate), its arm leaning back 15°. Wheels are round: it rolls back about 3° until its back plate touches, and rests there, its centre of mass 18 mm inside wheels and plate."
parts:
  base: module
  arm: chain3
connections:
- [base.front, arm.m1.back, 0]
root: base
state:
  base.tilt: 90deg
  arm.m1.tilt: 15deg
