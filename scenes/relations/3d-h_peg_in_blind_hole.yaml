kind: scene
description: a square peg at the bottom of a blind hole (3d-h)
units: {length: mm}
manipulated: peg
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: block
    fixed: true
    shape:
      difference:
        - {box: {size: [100, 100, 40]}}
        - {box: {size: [20, 20, 40]}, pose: {position: [0, 0, 10]}}
    pose: {position: [0, 0, 20]}
  - id: peg
    shape: {box: {size: [20, 20, 50]}}
    pose: {position: [0, 0, 35]}
