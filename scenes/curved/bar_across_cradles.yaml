kind: scene
description: the bar laid across the two bodies' half-round cradles (000 Figures 6-7), 3d-d PC-NC
units: {length: mm}
manipulated: bar
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: body-1
    fixed: true
    shape:
      difference:
        - {box: {size: [40, 30, 40]}}
        - {cylinder: {radius: 8, height: 60}, name: cradle, pose: {position: [0, 0, 20], rpy: [90, 0, 0]}}
    pose: {position: [-60, 0, 20], rpy: [0, 0, 90]}
  - id: body-2
    fixed: true
    shape:
      difference:
        - {box: {size: [40, 30, 40]}}
        - {cylinder: {radius: 8, height: 60}, name: cradle, pose: {position: [0, 0, 20], rpy: [90, 0, 0]}}
    pose: {position: [60, 0, 20], rpy: [0, 0, 90]}
  - id: bar
    shape: {cylinder: {radius: 8, height: 180}, name: bar}
    pose: {position: [0, 0, 40], rpy: [0, 90, 0]}
    grasps:
      - {name: middle, position: [0, 0, 0], approach: [-1, 0, 0], closing: [0, 1, 0], opening: 30}
      - {name: end, position: [0, 0, 80], approach: [-1, 0, 0], closing: [0, 1, 0], opening: 30}
