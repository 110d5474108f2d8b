kind: scene
description: 'a conical plug seated in a countersink: one conical surface contact, PC-NC; its normals form a cone, so the plug can only leave upwards (3d-f)'
units: {length: mm}
manipulated: plug
objects:
  - id: plate
    fixed: true
    shape:
      difference:
        - box: {size: [60, 60, 20]}
        - cone: {radius_bottom: 5, radius_top: 15, height: 20.2}
          name: countersink
    pose: {position: [0, 0, 0]}
  - id: plug
    shape: {cone: {radius_bottom: 5, radius_top: 15, height: 20}, name: plug}
    pose: {position: [0, 0, 0]}
