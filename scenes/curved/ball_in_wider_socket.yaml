kind: scene
description: 'a ball of radius 8 at the bottom of a spherical socket of radius 12: a point contact, PE-NE of unequal curvature, 3d-a'
units: {length: mm}
manipulated: ball
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: block
    fixed: true
    shape:
      difference:
        - {box: {size: [40, 40, 30]}}
        - {sphere: {radius: 12}, name: socket, pose: {position: [0, 0, 15]}}
    pose: {position: [0, 0, 15]}
  - id: ball
    shape: {sphere: {radius: 8}, name: ball}
    pose: {position: [0, 0, 26]}
