kind: scene
description: a block held in free space above the table (3d-s)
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
    pose: {position: [0, 0, 100]}
