modcad: 1
name: module_leaning_forward
description: "One module on its wheels with its front plate tilted 45° up and forward, so its weight is ahead of the axle and nothing is low enough to catch it: it rolls forward and over (30° and on)."
parts:
  m: module
state:
  m.tilt: 45deg
