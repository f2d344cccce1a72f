modcad: 1
name: walkbot_colliding_gait
description: "The paper's Fig. 5b, a gait whose legs collide: the walkbot lifts its front left leg and swings it back, into its rear left leg."
parts:
  w: walkbot
behaviors:
  lift_front_left: parallel(set(w.b.f1.m1.tilt, 30deg, speed=30deg/s), set(w.b.f1.m2.tilt, -60deg, speed=60deg/s), set(w.b.f1.m3.tilt, 30deg, speed=30deg/s))
  swing_back: parallel(set(w.b.f1.m1.tilt, -60deg, speed=60deg/s), set(w.b.f1.m2.tilt, -30deg, speed=30deg/s))
  bad_walk: series(lift_front_left, swing_back)
