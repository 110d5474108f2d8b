kind: scene
description: 'the gear slid down the shaft onto the base plate: its 12.1 mm bore on the 12 mm shaft, 3d-h'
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
- id: shaft
  fixed: true
  shape:
    step: {file: parts/shaft_12.step}
    name: shaft
  pose:
    position: [0, 0, 0]
- id: gear
  shape:
    step: {file: parts/gear_m2z24.step}
    name: gear
  pose:
    position: [0, 0, 10]
  grasps:
  - name: rim
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 60
