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
    pose: {position: [0, 0, 34.641016], rpy: [35.26439, 45, 0]}
