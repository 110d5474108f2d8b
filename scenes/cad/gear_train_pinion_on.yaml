kind: scene
description: 'the pinion slid down the right shaft onto the plate; the gear still on the part table'
units: {length: mm}
manipulated: pinion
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
    position: [300, 0, 0]
  grasps:
  - name: rim
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 60
