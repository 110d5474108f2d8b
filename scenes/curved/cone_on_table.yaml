kind: scene
description: 'a cone lying on its side: it touches the table along a generator, a line contact, PC-PL, 3d-a'
units: {length: mm}
manipulated: cone
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: cone
    shape: {cone: {radius_bottom: 20, height: 60}, name: cone}
    pose: {position: [0, 0, 9.486833], rpy: [0, 108.434949, 0]}
