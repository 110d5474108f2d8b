kind: scene
description: a block filling a closed cavity (3d-i)
units: {length: mm}
manipulated: block
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: case
    fixed: true
    shape:
      difference:
        - {box: {size: [80, 80, 80]}}
        - {box: {size: [40, 40, 40]}}
    pose: {position: [0, 0, 40]}
  - id: block
    shape: {box: {size: [40, 40, 40]}}
    pose: {position: [0, 0, 40]}
