# Revolute task models (issue 32): a part turned in place about the axis its
# contacts leave free (its rotational relation is free-about-axis, or a screw),
# not detached nor carried: a knob turned on its shaft, a shaft turned in its
# bore, a bar rolled in its cradles. The recognition finds such a step when the
# part keeps its contacts and its pose after is its pose before turned about
# that axis (advanced by the pitch on a screw); the turn's axis, size and sense
# are observables. The macro turns it with the screw primitive: a pitch of 0 is
# a pure turn, and turns beyond the wrist's range are regrasps.
kind: task_models
models:
  - id: turn-in-blind-hole
    from: 3d-h
    to: 3d-h
    family: revolute
    macro: turn-about-axis
    description: turn a knob on its shaft, a plug in its socket, a shaft seated in a bore
    slots: &turn_slots
      - {symbol: TA, name: turn-axis, type: vector, observe: turn-axis,
         meaning: "the axis the contacts leave free, the sense of the turn's right hand"}
      - {symbol: TP, name: turn-point, type: vector, observe: turn-point,
         meaning: "a point of that axis (the shaft's, a hinge's)"}
      - {symbol: TN, name: turns, type: scalar, observe: turn-turns,
         meaning: "how far the part turned, in turns"}
      - {symbol: PI, name: pitch, type: scalar, observe: turn-pitch,
         meaning: "advance per turn along TA: 0 for a turn, a thread's pitch for a screw"}
      - {symbol: HD, name: sense, type: scalar, observe: turn-sense,
         meaning: "+1: the turn and the advance go together (a right-hand screw), -1 against"}
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "the part's position after the turn"}

  - id: turn-in-through-hole
    from: 3d-e
    to: 3d-e
    family: revolute
    macro: turn-about-axis
    description: turn a shaft in a bore it passes through, a nut on a stud before it seats
    slots: *turn_slots

  - id: roll-in-cradles
    from: 3d-d
    to: 3d-d
    family: revolute
    macro: turn-about-axis
    description: roll a bar about its axis in half-round cradles
    slots: *turn_slots
