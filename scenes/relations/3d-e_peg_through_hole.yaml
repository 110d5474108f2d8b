kind: scene
description: a square peg through a square hole in a plate on stands (3d-e)
units: {length: mm}
manipulated: peg
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: plate
    fixed: true
    shape:
      difference:
        - {box: {size: [100, 100, 20]}}
        - {box: {size: [20, 20, 40]}}
    pose: {position: [0, 0, 60]}
  - id: peg
    shape: {box: {size: [20, 20, 60]}}
    pose: {position: [0, 0, 70]}
