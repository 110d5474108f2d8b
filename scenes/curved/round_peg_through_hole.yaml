kind: scene
description: a round peg through a round hole of its radius, 3d-e PC-NC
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
        - {cylinder: {radius: 10, height: 40}, name: hole}
    pose: {position: [0, 0, 60]}
  - id: peg
    shape: {cylinder: {radius: 10, height: 60}, name: peg}
    pose: {position: [0, 0, 70]}
