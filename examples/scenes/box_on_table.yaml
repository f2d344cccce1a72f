# A 50 g box (11.8 × 6 × 10 cm) on a narrow table, between the centaur's open forearms:
#   modcad simulate centaur -b pick_and_carry --scene examples/scenes/box_on_table.yaml
# The table top is below the arms, so they can swing the box off it and round.
props:
  - {name: table, size: [0.05, 0.05, 0.35], position: [0.0, 0.2, 0.175], fixed: true, rgba: [0.55, 0.45, 0.35, 1]}
  - {name: box, size: [0.118, 0.06, 0.10], position: [0.0, 0.2, 0.40], mass: 0.05}
