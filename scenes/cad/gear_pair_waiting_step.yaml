kind: scene
description: 'a spur gear (module 2, 24 teeth) on the part table; its pinion (module 2, 16 teeth) on the right of two 12 mm shafts 40.1 mm apart (STEP)'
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
- id: plate
  fixed: true
  shape:
    step: {file: parts/gear_plate.step}
    name: plate
  pose:
    position: [0, 0, 0]
- id: pinion
  fixed: true
  shape:
    step: {file: parts/gear_m2z16.step}
    name: pinion
  pose:
    position: [20.05, 0, 10]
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
    closing: [0, 1, 0]
    opening: 60
