kind: scene
description: 'a bar of radius 16 lying along a half-round cradle of radius 8: it rests on the cradle''s two rims, two line contacts, 3d-c'
units: {length: mm}
manipulated: bar
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: cradle
    fixed: true
    # The rims run along y at x = +-8, z = 40, past both of the bar's ends;
    # the bar's axis lies sqrt(16^2 - 8^2) = 13.856 mm above them.
    shape:
      difference:
        - {box: {size: [40, 50, 40]}}
        - {cylinder: {radius: 8, height: 60}, name: cradle, pose: {position: [0, 0, 20], rpy: [90, 0, 0]}}
    pose: {position: [0, 0, 20]}
  - id: bar
    shape: {cylinder: {radius: 16, height: 40}, name: bar}
    pose: {position: [0, 0, 53.8564065], rpy: [90, 0, 0]}
