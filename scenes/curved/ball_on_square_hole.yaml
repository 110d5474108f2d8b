kind: scene
description: 'a ball of radius 15 resting on a square hole 20 mm wide: it touches each of the four edges at its middle, four point contacts PE-PL, 3d-f (a pyramid of directions it can lift along)'
units: {length: mm}
manipulated: ball
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: plate
    fixed: true
    # The hole's edges run 10 mm from its axis at the plate's top, z = 70;
    # the ball's centre lies sqrt(15^2 - 10^2) = 11.18 mm above them.
    shape:
      difference:
        - {box: {size: [100, 100, 20]}}
        - {box: {size: [20, 20, 40]}}
    pose: {position: [0, 0, 60]}
  - id: ball
    shape: {sphere: {radius: 15}, name: ball}
    pose: {position: [0, 0, 81.1803399]}
