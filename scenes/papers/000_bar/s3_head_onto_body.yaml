kind: scene
description: a head put over the bar onto body-2, its cradle on the bar (3d-s to 3d-d, NC-PC and PL-PL)
units: {length: mm}
manipulated: head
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
- id: body-1
  fixed: true
  shape:
    difference:
    - box:
        size: [40, 50, 40]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, 20]
        rpy: [90, 0, 0]
    - cylinder: {radius: 4, height: 20}
      name: thread
      pose:
        position: [18, 0, 10]
  pose:
    position: [-60, 0, 20]
    rpy: [0, 0, 90]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 18}
- id: body-2
  fixed: true
  shape:
    difference:
    - box:
        size: [40, 50, 40]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, 20]
        rpy: [90, 0, 0]
    - cylinder: {radius: 4, height: 20}
      name: thread
      pose:
        position: [18, 0, 10]
  pose:
    position: [60, 0, 20]
    rpy: [0, 0, 90]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 18}
- id: bar
  shape:
    cylinder: {radius: 8, height: 180}
    name: bar
  pose:
    position: [0, 0, 40]
    rpy: [0, 90, 0]
  grasps:
  - name: middle
    position: [0, 0, 0]
    approach: [-1, 0, 0]
    closing: [0, 1, 0]
    opening: 30
  - name: end
    position: [0, 0, 75]
    approach: [-1, 0, 0]
    closing: [0, 1, 0]
    opening: 30
- id: bolt
  shape:
    union:
    - cylinder: {radius: 4, height: 16}
      name: shank
      pose:
        position: [0, 0, -8]
    - cylinder: {radius: 7, height: 5}
      name: head
      pose:
        position: [0, 0, 2.5]
  pose:
    position: [-60, 18, 40]
  features:
  - surface: shank
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 16}
  grasps:
  - name: head
    position: [0, 0, 2.5]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
- id: head
  shape:
    difference:
    - box:
        size: [40, 30, 20]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, -10]
        rpy: [90, 0, 0]
  pose:
    position: [60, 0, 50]
    rpy: [0, 0, 90]
  grasps:
  # The grasp point is where the fingertips close: 10 mm down the head's 20 mm
  # sides (at its top face the fingers would hold nothing).
  - name: top
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 50
