modcad: 1
name: old_puma_leaning
description: "The 4-module PUMA on its wheels with its arm leaning back 35°: it rolls back onto its back plate, but its centre of mass is then beyond the plate's edge, and it tips over backwards."
parts:
  puma: old_puma.yaml
state:
  puma.arm.m1.tilt: 35deg
