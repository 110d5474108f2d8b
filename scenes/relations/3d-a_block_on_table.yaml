kind: scene
description: a block on a table (3d-a)
units: {length: mm}
manipulated: block
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: block
    shape: {box: {size: [40, 40, 40]}}
    pose: {position: [0, 0, 20]}
    grasps:
      - {name: top, position: [0, 0, 0], approach: [0, 0, 1], closing: [1, 0, 0], opening: 60}
