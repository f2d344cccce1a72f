modcad: 1
name: module
description: One SMORES module, the order-0 configuration.
module: smores
behaviors:
  drive: parallel(spin(module.left, -138deg/s, for=3s), spin(module.right, -138deg/s, for=3s))
  turn_left: parallel(spin(module.left, 138deg/s, for=1s), spin(module.right, -138deg/s, for=1s))
  turn_right: parallel(spin(module.left, -138deg/s, for=1s), spin(module.right, 138deg/s, for=1s))
  forward: parallel(spin(module.left, -138deg/s, for=1s), spin(module.right, -138deg/s, for=1s))
  backward: parallel(spin(module.left, 138deg/s, for=1s), spin(module.right, 138deg/s, for=1s))
