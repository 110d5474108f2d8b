kind: scene
description: 'a bar of radius 4 resting at the bottom of a pulley groove of radius 6 (the inner side of a torus): a point contact, PC-HY of unequal curvature, 3d-a'
units: {length: mm}
manipulated: bar
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: pulley
    fixed: true
    # A disc with a round groove around its rim; its axis along y. The groove's
    # bottom is 34 mm from the axis, at z = 84 on top.
    shape:
      difference:
        - {cylinder: {radius: 40, height: 16}}
        - {torus: {major: 40, minor: 6}, name: groove}
    pose: {position: [0, 0, 50], rpy: [90, 0, 0]}
  - id: bar
    shape: {cylinder: {radius: 4, height: 120}, name: bar}
    pose: {position: [0, 0, 88], rpy: [0, 90, 0]}
