kind: scene
description: 'a cube resting in a spherical cup on its four lower corners: four point contacts PL-NE, normals toward the cup''s centre, 3d-f (it can lift within 45 degrees of straight up)'
units: {length: mm}
manipulated: cube
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: cup
    fixed: true
    # A hemispherical cup of radius 20, its centre at the block's top, z = 30.
    shape:
      difference:
        - {box: {size: [60, 60, 30]}}
        - {sphere: {radius: 20}, name: cup, pose: {position: [0, 0, 15]}}
    pose: {position: [0, 0, 15]}
  - id: cube
    # Its lower corners lie sqrt(20^2 - 2 * 10^2) = 14.142 below the cup's
    # centre, 10 sqrt(2) from its axis: on the sphere.
    shape: {box: {size: [20, 20, 20]}}
    pose: {position: [0, 0, 25.8578644]}
