modcad: 1
name: flipped_grasper
description: A grasper whose fingers are joined to the other wheels of its palm's end modules (right instead of left), so on a walkbot they point up instead of down.
parts:
  palm: chain3
  f1: chain3
  f2: chain3
connections:
- [palm.m1.right, f1.m1.back, 0]
- [palm.m3.right, f2.m1.back, 0]
root: palm.m2
