# A 50 g box (6 × 9.5 × 6 cm) on a narrow stand at the centaur's right side, between its hooks:
#   modcad simulate centaur -b pick_and_carry --scene examples/scenes/box_beside.yaml
# The centaur reaches over, grips the box, swings it up over its back and walks away from the stand.
props:
  - {name: stand, size: [0.05, 0.05, 0.52], position: [0.1, 0.0, 0.26], fixed: true, rgba: [0.55, 0.45, 0.35, 1]}
  - {name: box, size: [0.06, 0.095, 0.06], position: [0.1, 0.0, 0.55], mass: 0.05, rgba: [0.85, 0.1, 0.1, 1]}
