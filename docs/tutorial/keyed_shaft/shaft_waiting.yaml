kind: scene
description: the keyed shaft waiting on the part table
units: {length: mm}
objects:
- id: table
  fixed: true
  role: table
  shape: {box: {size: [400, 400, 20]}}
  pose: {position: [0, 0, -10]}
- id: part-table
  fixed: true
  role: part-table
  shape: {box: {size: [200, 200, 20]}}
  pose: {position: [300, 0, -10]}
- id: hub
  fixed: true
  shape:
    difference:
    - box: {size: [60, 60, 40]}
    - cylinder: {radius: 5, height: 36}
      name: bore
      pose: {position: [0, 0, 2]}
  pose: {position: [0, 0, 20]}
  features:
  - surface: bore
    properties: {keyway: {width: 3}}
- id: shaft
  shape:
    union:
    - cylinder: {radius: 5, height: 30}
      name: shank
      pose: {position: [0, 0, -15]}
    - cylinder: {radius: 9, height: 6}
      name: collar
      pose: {position: [0, 0, 3]}
  pose: {position: [300, 0, 30]}
  features:
  - surface: shank
    properties: {key: {width: 3}}
  grasps:
  - {name: collar, position: [0, 0, 3], approach: [0, 0, 1], closing: [1, 0, 0], opening: 24}
