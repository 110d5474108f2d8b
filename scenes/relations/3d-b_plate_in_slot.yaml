kind: scene
description: a plate clamped between two parallel walls, not touching the floor (3d-b)
units: {length: mm}
manipulated: plate
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: left
    fixed: true
    shape: {box: {size: [20, 100, 100]}}
    pose: {position: [-15, 0, 50]}
  - id: right
    fixed: true
    shape: {box: {size: [20, 100, 100]}}
    pose: {position: [15, 0, 50]}
  - id: plate
    shape: {box: {size: [10, 60, 60]}}
    pose: {position: [0, 0, 60]}
