kind: scene
description: a rhombic wedge face down in a V of two ramps sloping 30 degrees (face on face twice, 3d-c; the faces are not square to each other)
units: {length: mm}
manipulated: wedge
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: ramp-left
    fixed: true
    shape: {box: {size: [60, 80, 10]}}
    pose: {position: [-36.9449, 0.0, 54.0096], rpy: [0, 30, 0]}
  - id: ramp-right
    fixed: true
    shape: {box: {size: [60, 80, 10]}}
    pose: {position: [36.9449, 0.0, 54.0096], rpy: [0, -30, 0]}
  - id: wedge
    # A rhombic prism, 120 degrees at its top and bottom edges, 40 mm wide: its
    # lower faces lie on the ramps' tops.
    shape:
      intersection:
        - {box: {size: [200, 60, 20]}, pose: {rpy: [0, 30, 0]}}
        - {box: {size: [200, 60, 20]}, pose: {rpy: [0, -30, 0]}}
    pose: {position: [0, 0, 50]}
