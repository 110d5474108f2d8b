# The two global task models that complete every step (001 section 4.4): the
# object is detached from where it waited (the part table), carried through
# free space above a safe height, and brought to the approach position of the
# step's own task model. They are not arcs of the procedure tree.
kind: task_models
models:
  - id: a-to-s
    from: 3d-a
    to: 3d-s
    family: global
    macro: detach
    description: lift the object off its support along the support's free direction
    slots:
      - {symbol: SN, name: support-direction, type: vector, observe: start-support-direction,
         meaning: "admissible direction of the object's start relation (the part table's normal)"}
      - {symbol: DD, name: depart-distance, type: scalar, observe: depart-distance,
         meaning: "how far to lift before the free-space transfer (a setting)"}

  - id: s-to-s
    from: 3d-s
    to: 3d-s
    family: global
    macro: transfer
    description: rise to the safe height, travel across, descend to the approach position
    slots:
      - {symbol: SP, name: lifted-position, type: vector, observe: lifted-position,
         meaning: "position of the object before the step, lifted by the detach"}
      - {symbol: AP, name: approach-position, type: vector, observe: approach-position,
         meaning: "the approach position of the step's own task model"}
      - {symbol: SH, name: safe-height, type: scalar, observe: safe-height,
         meaning: "height above which space is free (a setting)"}
      - {symbol: UP, name: up, type: vector, observe: up-direction,
         meaning: "the world's up direction (a setting)"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "the part's final orientation, taken at the safe height"}
