kind: scene
description: 'a ball resting in a fixed ring: it touches the tube along a circle on its inner side (PE-HY), the ring''s normals leaning in, 3d-f (it can lift within 51.3 degrees of straight up)'
units: {length: mm}
manipulated: ball
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: ring
    fixed: true
    # The tube's centre circle has radius 15 at z = 50; the ball's centre is
    # minor + radius = 4 + 20 = 24 from it: sqrt(24^2 - 15^2) = 18.73 above.
    shape: {torus: {major: 15, minor: 4}, name: ring}
    pose: {position: [0, 0, 50]}
  - id: ball
    shape: {sphere: {radius: 20}, name: ball}
    pose: {position: [0, 0, 68.7349940]}
