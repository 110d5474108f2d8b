kind: scene
description: 'a bar laid across another at right angles: crossed cylinders touch at a point, PC-PC, 3d-a'
units: {length: mm}
manipulated: top
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: bottom
    fixed: true
    shape: {cylinder: {radius: 8, height: 150}, name: bottom}
    pose: {position: [0, 0, 8], rpy: [90, 0, 0]}
  - id: top
    shape: {cylinder: {radius: 6, height: 150}, name: top}
    pose: {position: [0, 0, 22], rpy: [0, 90, 0]}
