kind: scene
description: a block in a corner of the floor and two walls (3d-f)
units: {length: mm}
manipulated: block
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: wall-x
    fixed: true
    shape: {box: {size: [20, 400, 100]}}
    pose: {position: [-30, 0, 50]}
  - id: wall-y
    fixed: true
    shape: {box: {size: [400, 20, 100]}}
    pose: {position: [0, -30, 50]}
  - id: block
    shape: {box: {size: [40, 40, 40]}}
    pose: {position: [0, 0, 20]}
