kind: scene
description: a cube balanced on one corner (vertex-face, 3d-a)
units: {length: mm}
manipulated: cube
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: cube
    shape: {box: {size: [40, 40, 40]}}
    # rpy (35.26, 45, 0) puts a corner lowest, 33.854 mm below the centre
    pose: {position: [0, 0, 33.854107], rpy: [35.26439, 45, 0]}
