kind: scene
description: 'a ball of radius 10 resting on a bar of radius 8 lying on the table: a sphere on a cylinder touches at a point, PE-PC, 3d-a'
units: {length: mm}
manipulated: ball
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: bar
    fixed: true
    shape: {cylinder: {radius: 8, height: 150}, name: bar}
    pose: {position: [0, 0, 8], rpy: [90, 0, 0]}
  - id: ball
    shape: {sphere: {radius: 10}, name: ball}
    pose: {position: [0, 0, 26]}
