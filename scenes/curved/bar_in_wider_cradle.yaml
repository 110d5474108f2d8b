kind: scene
description: 'a bar of radius 10 resting in a half-round cradle of radius 15: a line contact, PC-NC of unequal curvature, 3d-a'
units: {length: mm}
manipulated: bar
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: cradle
    fixed: true
    shape:
      difference:
        - {box: {size: [40, 50, 40]}}
        - {cylinder: {radius: 15, height: 60}, name: groove, pose: {position: [0, 0, 20], rpy: [90, 0, 0]}}
    pose: {position: [0, 0, 20]}
  - id: bar
    shape: {cylinder: {radius: 10, height: 120}, name: bar}
    pose: {position: [0, 0, 35], rpy: [90, 0, 0]}
