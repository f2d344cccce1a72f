modcad: 1
name: walkbot_colliding_gait
description: "The paper's Fig. 5b, a gait whose legs collide: the walkbot lifts its front-left leg and swings it back, into its rear-left leg."
parts:
  w: walkbot
behaviors:
  lift_front_left: parallel(set(w.a.palm.m3.left, 40deg, speed=87deg/s), set(w.a.f2.m2.tilt, -63deg, speed=124deg/s), set(w.a.f2.m3.tilt, 22deg, speed=35deg/s))
  swing_back: parallel(set(w.a.palm.m3.left, -30deg), set(w.a.f2.m2.tilt, -80deg))
  bad_walk: series(w.shift_forward, w.step_rear_left, lift_front_left, swing_back)
