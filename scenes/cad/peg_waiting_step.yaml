kind: scene
description: 'a 16 mm peg (filleted top, chamfered tip) standing on the part table; a 9 mm plate with a 16.52 mm bore on the table'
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
    step: {file: parts/plate_bore.step}
    name: plate
  pose:
    position: [0, 0, 0]
- id: peg
  shape:
    step: {file: parts/peg_16.step}
    name: peg
  pose:
    position: [300, 0, 0]
  grasps:
  - name: shank
    position: [0, 0, 22]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 30
