kind: scene
description: 'a square bar turned on its edge, laid across another turned the same way at right angles: the two ridges cross at a point, normal up, 3d-a'
units: {length: mm}
manipulated: bar
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: ridge
    fixed: true
    shape: {box: {size: [200, 20, 20]}}
    pose: {position: [0, 0, 14.142136], rpy: [45, 0, 0]}
  - id: bar
    shape: {box: {size: [20, 120, 20]}}
    pose: {position: [0, 0, 42.426407], rpy: [0, 45, 0]}
