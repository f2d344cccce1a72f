# A made-up module type for the tests: a ball with a turning cap on top. It
# exists to show that a module of another shape needs only a data file.
name: ball
description: A ball-bodied module with a cap that spins about its vertical axis.
pitch: {value: 0.11, unit: m, source: "estimated: test module, ball and cap"}

joints:
  - name: spin
    kind: continuous
    max_speed: {value: 3.0, unit: rad/s, source: "estimated: test module"}
    max_torque: {value: 1.0, unit: N*m, source: "estimated: test module"}

links:
  - name: body
    mass: {value: 0.200, unit: kg, source: "estimated: test module"}
    centre_of_mass: {value: [0.0, 0.0, 0.0], unit: m, source: "estimated: symmetric ball"}
    shapes:
      - {kind: sphere, name: ball, centre: [0.0, 0.0, 0.0], radius: 0.05, source: "estimated: test module"}
  - name: cap
    parent: body
    joint: spin
    origin: [0.0, 0.0, 0.05]
    axis: [0.0, 0.0, 1.0]
    mass: {value: 0.050, unit: kg, source: "estimated: test module"}
    centre_of_mass: {value: [0.0, 0.0, 0.005], unit: m, source: "estimated: middle of the cap"}
    shapes:
      - {kind: box, name: cap, look: shade, centre: [0.0, 0.0, 0.005], half_extents: [0.03, 0.02, 0.005],
         source: "estimated: test module"}
      - {kind: sphere, name: knob, centre: [0.0, 0.0, 0.008], radius: 0.004, source: "estimated: test module"}

faces:
  - {name: top, link: cap, position: [0.0, 0.0, 0.01], normal: [0.0, 0.0, 1.0], x_axis: [1.0, 0.0, 0.0]}
  - {name: bottom, link: body, position: [0.0, 0.0, -0.05], normal: [0.0, 0.0, -1.0], x_axis: [1.0, 0.0, 0.0]}

connector:
  offsets_deg: [0, 90, 180, 270]
  normal_force: {value: 50.0, unit: N, source: "estimated: test module"}
  shear_force: {value: 20.0, unit: N, source: "estimated: test module"}
  bending_moment: {value: 1.0, unit: N*m, source: "estimated: test module"}

friction:
  tyre: {value: 1.0, unit: "1", source: "estimated: test module"}
  body: {value: 0.5, unit: "1", source: "estimated: test module"}

simulation:
  servo_gain: {value: 50.0, unit: N*m/rad, source: "estimated: test module"}
  joint_damping: {value: 0.05, unit: N*m*s/rad, source: "estimated: test module"}
  armature: {value: 0.002, unit: kg*m^2, source: "estimated: test module"}
