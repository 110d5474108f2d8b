# Mechanical properties of global surfaces (000, section 3.3) and the rules by
# which two of them mate. A property names the surface classes that can carry
# it and its parameters; a mate names two properties (either may be on the
# manipulated object) and the parameters that must agree. Adding a property is
# an edit here; a task model then asks for a mate by id (`mechanical-mate`).
kind: mechanical_properties
properties:
  - id: bolt
    description: an external thread on a bolt's shank or a stud
    surface_classes: [PC]
    # A thread recovered from a mesh's helical flanks (docs/cad.md) is a bolt
    # without a word in the scene; a feature that states the bolt wins.
    measured:
      from: thread
      when: {external: true}
      parameters: {pitch: pitch, diameter: diameter, depth: length, hand: hand}
    parameters:
      - {name: pitch, type: length, required: true, description: axial distance between threads}
      - {name: diameter, type: length, required: true, description: nominal (major) diameter}
      - {name: depth, type: length, required: true, description: threaded length that engages}
      - {name: hand, type: choice, choices: [right, left], default: right, description: thread handedness}
  - id: nut
    description: an internal thread, in a nut or a threaded hole
    surface_classes: [NC]
    measured:
      from: thread
      when: {external: false}
      parameters: {pitch: pitch, diameter: diameter, depth: length, hand: hand}
    parameters:
      - {name: pitch, type: length, required: true, description: axial distance between threads}
      - {name: diameter, type: length, required: true, description: nominal (major) diameter}
      - {name: depth, type: length, required: true, description: threaded length of the hole or nut}
      - {name: hand, type: choice, choices: [right, left], default: right, description: thread handedness}
  - id: snap-hook
    description: a cantilever hook that deflects and catches a recess
    surface_classes: [PL, PC]
    parameters:
      - {name: width, type: length, required: true, description: width of the hook}
      - {name: undercut, type: length, required: true, description: depth of the catch}
  - id: snap-recess
    description: the recess or edge a snap hook catches
    surface_classes: [PL, NC]
    parameters:
      - {name: width, type: length, required: true, description: width of the recess}
      - {name: undercut, type: length, required: true, description: depth of the catch}
  - id: gear
    description: a spur gear's toothed rim
    surface_classes: [PC, NC]
    parameters:
      - {name: module, type: length, required: true, description: pitch diameter over tooth count}
      - {name: teeth, type: count, required: true, description: number of teeth}
      - {name: pressure_angle, type: angle, default: 20.0, description: pressure angle in degrees}
mates:
  - id: bolt-nut
    description: a bolt screws into a nut or a threaded hole of the same thread
    between: [bolt, nut]
    equal:
      - {parameter: pitch, relative_tolerance: 0.01}
      - {parameter: diameter, relative_tolerance: 0.02}
      - {parameter: hand}
  - id: snap-fit
    description: a snap hook catches a recess of its width
    between: [snap-hook, snap-recess]
    equal:
      - {parameter: width, relative_tolerance: 0.05}
  - id: gear-mesh
    description: two gears mesh when module and pressure angle agree
    between: [gear, gear]
    equal:
      - {parameter: module, relative_tolerance: 0.001}
      - {parameter: pressure_angle, relative_tolerance: 0.001}
