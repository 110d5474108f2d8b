kind: scene
description: 'head-1 over body-1''s studs onto the bar (3d-h: over the studs, then down)'
units: {length: mm}
manipulated: head-1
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
      size: [300, 300, 20]
  pose:
    position: [400, 0, -10]
- id: body-1
  fixed: true
  shape:
    difference:
    - union:
      - box:
          size: [40, 50, 40]
      - cylinder: {radius: 4, height: 30}
        name: stud-a
        pose:
          position: [0, 18, 35]
      - cylinder: {radius: 4, height: 30}
        name: stud-b
        pose:
          position: [0, -18, 35]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, 20]
        rpy: [0, 90, 0]
  pose:
    position: [-60, 0, 20]
  features:
  - surface: stud-a
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 30}
  - surface: stud-b
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 30}
- id: body-2
  fixed: true
  shape:
    difference:
    - union:
      - box:
          size: [40, 50, 40]
      - cylinder: {radius: 4, height: 30}
        name: stud-a
        pose:
          position: [0, 18, 35]
      - cylinder: {radius: 4, height: 30}
        name: stud-b
        pose:
          position: [0, -18, 35]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, 20]
        rpy: [0, 90, 0]
  pose:
    position: [60, 0, 20]
  features:
  - surface: stud-a
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 30}
  - surface: stud-b
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 30}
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
- id: head-1
  shape:
    difference:
    - box:
        size: [40, 50, 20]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, -10]
        rpy: [0, 90, 0]
    - cylinder: {radius: 4, height: 40}
      name: hole-a
      pose:
        position: [0, 18, 0]
    - cylinder: {radius: 4, height: 40}
      name: hole-b
      pose:
        position: [0, -18, 0]
  pose:
    position: [-60, 0, 50]
  grasps:
  - name: top
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 60
- id: head-2
  shape:
    difference:
    - box:
        size: [40, 50, 20]
    - cylinder: {radius: 8, height: 60}
      name: cradle
      pose:
        position: [0, 0, -10]
        rpy: [0, 90, 0]
    - cylinder: {radius: 4, height: 40}
      name: hole-a
      pose:
        position: [0, 18, 0]
    - cylinder: {radius: 4, height: 40}
      name: hole-b
      pose:
        position: [0, -18, 0]
  pose:
    position: [420, 80, 10]
  grasps:
  - name: top
    position: [0, 0, 5]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 60
- id: nut-1
  shape:
    difference:
    - intersection:
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 0]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 60]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 120]
      name: hex
    - cylinder: {radius: 4, height: 20}
      name: thread
  pose:
    position: [500, -90, 3.25]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 6.5}
  grasps:
  - name: flats
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
- id: nut-2
  shape:
    difference:
    - intersection:
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 0]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 60]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 120]
      name: hex
    - cylinder: {radius: 4, height: 20}
      name: thread
  pose:
    position: [500, -30, 3.25]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 6.5}
  grasps:
  - name: flats
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
- id: nut-3
  shape:
    difference:
    - intersection:
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 0]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 60]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 120]
      name: hex
    - cylinder: {radius: 4, height: 20}
      name: thread
  pose:
    position: [500, 30, 3.25]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 6.5}
  grasps:
  - name: flats
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
- id: nut-4
  shape:
    difference:
    - intersection:
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 0]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 60]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 120]
      name: hex
    - cylinder: {radius: 4, height: 20}
      name: thread
  pose:
    position: [500, 90, 3.25]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 6.5}
  grasps:
  - name: flats
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
