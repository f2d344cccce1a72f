modcad: 1
name: module
description: One SMORES module, the order-0 configuration.
module: smores
