kind: scene
description: a bar lying in a pulley's groove of its radius (the inner side of a torus, hyperbolic), curved PC-HY, 3d-d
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
    # A disc with a round groove around its rim; its axis along y.
    shape:
      difference:
        - {cylinder: {radius: 40, height: 16}}
        - {torus: {major: 40, minor: 6}, name: groove}
    pose: {position: [0, 0, 50], rpy: [90, 0, 0]}
  - id: bar
    shape: {cylinder: {radius: 6, height: 120}, name: bar}
    pose: {position: [0, 0, 90], rpy: [0, 90, 0]}
