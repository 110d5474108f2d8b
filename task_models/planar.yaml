# The thirteen task models of the planar procedure tree (001, Tables 2-3,
# Figures 7-8). Each arc was found by disassembling the richer relation: a
# direct detach motion if one exists, else a lateral motion that breaks
# contact, and among candidates the one that removes the fewest face contacts.
# Read as assembly: from the simpler relation `from` to the richer `to`.
#
# Slot lists shared by several models are written once (YAML anchors, `&name`)
# and reused (`*name`); a model may always write its own list instead.
kind: task_models
models:
  - id: s-to-a
    from: 3d-s
    to: 3d-a
    family: planar
    macro: move-to-contact
    description: translate toward the contact face until face contact, then fit the faces
    slots: &contact_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the manipulated object"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the manipulated object"}
      - {symbol: AN, name: approach-direction, type: vector, observe: new-contact-direction,
         meaning: "centre direction of the admissible region of the contacts this step makes"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the object travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the final guarded motion starts"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: s-to-b
    from: 3d-s
    to: 3d-b
    family: planar
    macro: insert-between
    description: align between two parallel faces, then translate between them
    slots: *contact_slots

  - id: a-to-b
    from: 3d-a
    to: 3d-b
    family: planar
    macro: move
    description: the a contact already aligns the object; translate parallel to the faces
    slots: &move_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the manipulated object"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the manipulated object"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: a-to-c
    from: 3d-a
    to: 3d-c
    family: planar
    macro: slide-to-contact
    description: slide on the a face toward the second face until two-face contact
    slots: &slide_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the manipulated object"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the manipulated object"}
      - {symbol: AN, name: approach-direction, type: vector, observe: new-contact-direction,
         meaning: "centre direction of the admissible region of the contacts this step makes, within the kept contacts' free directions"}
      - {symbol: KN, name: kept-direction, type: vector, observe: kept-contact-direction,
         meaning: "centre direction of the contacts the earlier arcs made: the slide presses against it to keep them"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the object travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the slide starts: where the earlier arc's guarded move ends"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: b-to-d
    from: 3d-b
    to: 3d-d
    family: planar
    macro: move-to-contact
    description: slide between the two parallel faces until the third face is met
    slots: *contact_slots

  - id: c-to-f
    from: 3d-c
    to: 3d-f
    family: planar
    macro: slide-to-contact
    description: slide along the intersection line of the two c faces until the third face is met
    slots: *slide_slots

  - id: d-to-g
    from: 3d-d
    to: 3d-g
    family: planar
    macro: slide-to-contact
    description: slide along the channel until the end stop is met (chosen over b-to-g by criterion 3)
    slots: *slide_slots

  - id: s-to-e
    from: 3d-s
    to: 3d-e
    family: planar
    macro: insert-into
    description: align with the insertion axis, then translate along it into the hole
    slots: &insert_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the manipulated object"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the manipulated object"}
      - {symbol: AN, name: approach-direction, type: vector, observe: insertion-axis,
         meaning: "the insertion axis, pointing out of the hole toward where the object came from"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the object travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the insertion starts, on the axis outside the hole"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: a-to-e
    from: 3d-a
    to: 3d-e
    family: planar
    macro: insert-between
    description: keep the a contact, align with the insertion axis, translate into the hole
    slots: *insert_slots

  - id: b-to-e
    from: 3d-b
    to: 3d-e
    family: planar
    macro: move
    description: the object is already constrained to the axis; translate along it
    slots: *move_slots

  - id: c-to-e
    from: 3d-c
    to: 3d-e
    family: planar
    macro: move
    description: the object is already constrained to the axis; translate along it
    slots: *move_slots

  - id: d-to-e
    from: 3d-d
    to: 3d-e
    family: planar
    macro: move
    description: the object is already constrained to the axis; translate along it
    slots: *move_slots

  - id: e-to-h
    from: 3d-e
    to: 3d-h
    family: planar
    macro: move-to-contact
    description: translate along the insertion axis to the bottom
    slots: *insert_slots
