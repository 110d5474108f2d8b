kind: scene
description: a tall block leaning on one bottom edge, another edge against a wall (edge-face twice, 3d-c)
units: {length: mm}
manipulated: block
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: wall
    fixed: true
    shape: {box: {size: [20, 400, 100]}}
    pose: {position: [-30, 0, 50]}
  - id: block
    shape: {box: {size: [40, 40, 60]}}
    pose: {position: [9.0545, 0, 35.0312], rpy: [0, 20, 0]}
