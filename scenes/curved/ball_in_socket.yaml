kind: scene
description: a ball seated in a hemispherical socket of its radius, 3d-h PE-NE
units: {length: mm}
manipulated: ball
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: socket
    fixed: true
    shape:
      difference:
        - {box: {size: [60, 60, 30]}}
        - {sphere: {radius: 12}, name: socket, pose: {position: [0, 0, 15]}}
    pose: {position: [0, 0, 15]}
  - id: ball
    shape: {sphere: {radius: 12}, name: ball}
    pose: {position: [0, 0, 30]}
