kind: scene
description: a block in a U-channel pushed against its end stop (3d-g)
units: {length: mm}
manipulated: block
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: channel
    fixed: true
    shape:
      difference:
        - {box: {size: [80, 200, 40]}}
        - {box: {size: [40, 220, 40]}, pose: {position: [0, 0, 20]}}
    pose: {position: [0, 0, 20]}
  - id: stop
    fixed: true
    shape: {box: {size: [80, 20, 60]}}
    pose: {position: [0, -30, 50]}
  - id: block
    shape: {box: {size: [40, 40, 30]}}
    pose: {position: [0, 0, 35]}
