kind: scene
description: "the gear slid down the left shaft into mesh with the pinion placed before"
units: {length: mm}
manipulated: gear
objects:
- id: table
  fixed: true
  role: table
  shape:
    box:
      size: [400, 400, 20]
  pose:
    position: [0, 0, -10]
- id: part-table
  fixed: true
  role: part-table
  shape:
    box:
      size: [200, 200, 20]
  pose:
    position: [300, 0, -10]
- id: plate
  fixed: true
  shape:
    mesh: {file: parts/gear_plate_coarse.stl}
    name: plate
  pose:
    position: [0, 0, 0]
- id: pinion
  shape:
    mesh: {file: parts/gear_m2z16_coarse.stl}
    name: pinion
  pose:
    position: [20.05, 0, 10]
  grasps:
  - name: rim
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 50
- id: gear
  shape:
    mesh: {file: parts/gear_m2z24_coarse.stl}
    name: gear
  pose:
    position: [-20.05, 0, 10]
    rpy: [0, 0, 7.5]
  grasps:
  - name: rim
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 60
