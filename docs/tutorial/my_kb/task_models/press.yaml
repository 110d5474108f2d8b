kind: macros
primitives:
  - id: press
    description: push the held object along a direction until the force reaches a limit
    text: "PRESSES (1, ({along}), {force})"
    arguments:
      - {name: along, type: vector, description: direction of the push}
      - {name: force, type: scalar, description: "force limit, newtons"}
macros:
  - id: insert-and-press
    description: align with the hub's axis, insert along it, then press the shaft home
    parameters: [NP, NR, AN, AP, PF]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NR}
      - {command: approach, to: NP, along: -AN}
      - {command: press, along: -AN, force: PF}
