kind: scene
description: 'a ball of radius 10 on the floor against a step 4 mm high: a point contact on the floor and one on the step''s edge (PE-PL each), 3d-c'
units: {length: mm}
manipulated: ball
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: step
    fixed: true
    # Its edge runs along y at x = 0, z = 4; the ball's centre, 10 above the
    # floor, is sqrt(10^2 - 6^2) = 8 mm from the edge across.
    shape: {box: {size: [40, 100, 4]}}
    pose: {position: [20, 0, 2]}
  - id: ball
    shape: {sphere: {radius: 10}, name: ball}
    pose: {position: [-8, 0, 10]}
