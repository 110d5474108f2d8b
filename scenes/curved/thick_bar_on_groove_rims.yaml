kind: scene
description: 'a bar of radius 8 across a pulley groove of radius 6: it rests on the groove''s two rims, two point contacts PC-HY, 3d-c'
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
    # A disc with a round groove around its rim; its axis along y. The
    # groove's rims are circles of radius 40 at y = +-6; on top they are at
    # z = 90, and the bar's axis lies sqrt(8^2 - 6^2) = 5.29 mm above them.
    shape:
      difference:
        - {cylinder: {radius: 40, height: 16}}
        - {torus: {major: 40, minor: 6}, name: groove}
    pose: {position: [0, 0, 50], rpy: [90, 0, 0]}
  - id: bar
    shape: {cylinder: {radius: 8, height: 120}, name: bar}
    pose: {position: [0, 0, 95.2915026], rpy: [0, 90, 0]}
