kind: scene
description: a plate lying across a ridge (the ridge's edge on the plate's underside, 3d-a)
units: {length: mm}
manipulated: plate
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: ridge
    fixed: true
    shape: {box: {size: [20, 200, 20]}}
    pose: {position: [0, 0, 5.857864], rpy: [0, 45, 0]}
  - id: plate
    shape: {box: {size: [60, 60, 10]}}
    pose: {position: [0, 0, 25]}
