kind: scene
description: 'a ball of radius 15 resting on the rim of a round hole of radius 10: a circle of contact (a line), PE-PL, 3d-f (the ball can lift within 48 degrees of straight up)'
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
    # The hole's rim is the circle of radius 10 at the plate's top, z = 70;
    # the ball's centre lies sqrt(15^2 - 10^2) = 11.18 mm above it.
    shape:
      difference:
        - {box: {size: [100, 100, 20]}}
        - {cylinder: {radius: 10, height: 40}, name: hole}
    pose: {position: [0, 0, 60]}
  - id: ball
    shape: {sphere: {radius: 15}, name: ball}
    pose: {position: [0, 0, 81.1803399]}
