kind: scene
description: 'a square key in a round bore, its four long edges on the wall: four line contacts PL-NC, normals all round the bore''s axis, 3d-e (it can only slide along the bore)'
units: {length: mm}
manipulated: key
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: plate
    fixed: true
    # A through bore of radius 10 along z; the plate's top at z = 30.
    shape:
      difference:
        - {box: {size: [60, 60, 30]}}
        - {cylinder: {radius: 10, height: 40}, name: bore}
    pose: {position: [0, 0, 15]}
  - id: key
    # Its diagonal is the bore's diameter: 20 / sqrt(2) = 14.142 a side.
    shape: {box: {size: [14.1421356, 14.1421356, 20]}}
    pose: {position: [0, 0, 15]}
