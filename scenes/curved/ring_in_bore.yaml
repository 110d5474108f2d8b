kind: scene
description: 'a ring held in a bore that its outer equator fills: a circle of contact (PE-NC), normals all round the bore''s axis, 3d-e (it can only slide along the bore)'
units: {length: mm}
manipulated: ring
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: plate
    fixed: true
    # A through bore of radius major + minor = 20 + 5 = 25.
    shape:
      difference:
        - {box: {size: [80, 80, 30]}}
        - {cylinder: {radius: 25, height: 40}, name: bore}
    pose: {position: [0, 0, 15]}
  - id: ring
    shape: {torus: {major: 20, minor: 5}, name: ring}
    pose: {position: [0, 0, 15]}
