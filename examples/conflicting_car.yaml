modcad: 1
name: conflicting_car
description: "The paper's behavior conflict: a car that drives and turns at once, so two behaviors command the same wheels."
parts:
  c: car
behaviors:
  confused: parallel(c.drive, c.turn_left)
