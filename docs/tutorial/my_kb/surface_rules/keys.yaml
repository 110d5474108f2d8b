# A keyed shaft and hub: a new mechanical property pair and its mating rule.
kind: mechanical_properties
properties:
  - id: key
    description: a feather key on a shaft
    surface_classes: [PC]
    parameters:
      - {name: width, type: length, required: true, description: width of the key}
  - id: keyway
    description: the slot in a hub that takes the key
    surface_classes: [NC]
    parameters:
      - {name: width, type: length, required: true, description: width of the slot}
mates:
  - id: key-keyway
    description: a keyed shaft slides into a hub whose keyway has the key's width
    between: [key, keyway]
    equal:
      - {parameter: width, relative_tolerance: 0.02}
