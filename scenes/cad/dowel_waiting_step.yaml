kind: scene
description: 'a 10 mm dowel pin standing on the part table; a block with a 10 mm blind hole on the table'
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
- id: block
  fixed: true
  shape:
    step: {file: parts/block_blind_hole.step}
    name: block
  pose:
    position: [0, 0, 0]
- id: dowel
  shape:
    step: {file: parts/dowel_10.step}
    name: dowel
  pose:
    position: [300, 0, 0]
  grasps:
  - name: middle
    position: [0, 0, 18]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
