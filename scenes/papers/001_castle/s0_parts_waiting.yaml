kind: scene
description: the castle, the block and the stick wait on the part table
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
      size: [300, 200, 20]
  pose:
    position: [400, 0, -10]
- id: castle
  shape:
    union:
    - box:
        size: [60, 60, 30]
      name: base
    - box:
        size: [15, 15, 20]
      pose:
        position: [-22.5, -22.5, 25]
    - box:
        size: [15, 15, 20]
      pose:
        position: [-22.5, 22.5, 25]
    - box:
        size: [15, 15, 20]
      pose:
        position: [22.5, -22.5, 25]
    - box:
        size: [15, 15, 20]
      pose:
        position: [22.5, 22.5, 25]
  pose:
    position: [340, 40, 15]
  grasps:
  # From above, the fingers on the base's sides: a Panda's wrist (100 mm across)
  # clears the table only this way; from the side it would sweep the table top.
  - name: top
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 80
  - name: base
    position: [0, 0, 0]
    approach: [0, 1, 0]
    closing: [1, 0, 0]
    opening: 80
- id: block
  shape:
    difference:
    - box:
        size: [40, 40, 40]
      name: block
    - box:
        size: [14, 14, 60]
      name: hole
  pose:
    position: [460, 40, 20]
  grasps:
  - name: top
    position: [0, 0, 10]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 60
  - name: top-y
    position: [0, 0, 10]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 60
- id: stick
  shape:
    box:
      size: [14, 14, 80]
    name: stick
  pose:
    position: [400, -60, 7]
    rpy: [0, 90, 0]
  grasps:
  - name: top
    position: [0, 0, 30]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 30
  - name: side
    position: [0, 0, 30]
    approach: [-1, 0, 0]
    closing: [0, 1, 0]
    opening: 30
