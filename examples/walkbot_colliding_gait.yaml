modcad: 1
name: walkbot_colliding_gait
description: "The paper's Fig. 5b: a walkbot gait in which the front and the rear leg on one side swing toward each other at the same time."
parts:
  w: walkbot
behaviors:
  scissor: parallel(set(w.a.f1.m2.tilt, 60deg), set(w.a.f2.m2.tilt, -60deg))
  bad_walk: series(w.ready, scissor, w.push)
