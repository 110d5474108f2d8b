kind: scene
description: 'a spur gear (module 2, 24 teeth) lying on the part table; a 12 mm shaft standing in its base plate'
units: {length: mm}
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
    position: [300, 0, 0]
  grasps:
  - name: rim
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 60
