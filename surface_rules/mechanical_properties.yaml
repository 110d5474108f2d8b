# Mechanical properties of global surfaces (000, section 3.3) and the rules by
# which two of them mate. A property names the surface classes that can carry
# it and its parameters; a mate names two properties (either may be on the
# manipulated object) and the parameters that must agree. Adding a property is
# an edit here; a task model then asks for a mate by id (`mechanical-mate`).
kind: mechanical_properties
# ISO 261 metric threads, [nominal diameter, pitch] mm: the coarse series and
# the common fine pitches. A thread measured from a part's mesh takes the
# nominal diameter of the one of its pitch nearest what it measures (within
# 6 percent): models of a loose fit cut a bolt's crest back and a nut's root
# deeper, so both measure off the nominal by the clearance.
standard_threads:
  - [1, 0.25]
  - [1.2, 0.25]
  - [1.4, 0.3]
  - [1.6, 0.35]
  - [2, 0.4]
  - [2.5, 0.45]
  - [3, 0.5]
  - [3.5, 0.6]
  - [4, 0.7]
  - [5, 0.8]
  - [6, 1.0]
  - [7, 1.0]
  - [8, 1.25]
  - [8, 1.0]
  - [10, 1.5]
  - [10, 1.25]
  - [10, 1.0]
  - [12, 1.75]
  - [12, 1.5]
  - [12, 1.25]
  - [14, 2.0]
  - [14, 1.5]
  - [16, 2.0]
  - [16, 1.5]
  - [18, 2.5]
  - [18, 1.5]
  - [20, 2.5]
  - [20, 1.5]
  - [22, 2.5]
  - [22, 1.5]
  - [24, 3.0]
  - [24, 2.0]
  - [27, 3.0]
  - [27, 2.0]
  - [30, 3.5]
  - [30, 2.0]
  - [33, 3.5]
  - [36, 4.0]
  - [36, 3.0]
  - [39, 4.0]
  - [42, 4.5]
  - [45, 4.5]
  - [48, 5.0]
  - [52, 5.0]
  - [56, 5.5]
  - [60, 5.5]
  - [64, 6.0]
# ISO 54 modules, mm (series 1 and 2). A gear measured from a part's teeth
# takes the one nearest its tip diameter's module, within 2 percent.
standard_modules: [0.5, 0.55, 0.6, 0.7, 0.75, 0.8, 0.9, 1, 1.125, 1.25, 1.375, 1.5, 1.75, 2,
                   2.25, 2.5, 2.75, 3, 3.5, 4, 4.5, 5, 5.5, 6, 7, 8, 9, 10, 11, 12, 14, 16,
                   18, 20, 22, 25, 28, 32, 36, 40, 45, 50]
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
    description: a cantilever hook that deflects and catches a recess (its catch face carries it)
    surface_classes: [PL, PC]
    parameters:
      - {name: width, type: length, required: true, description: width of the hook}
      - {name: undercut, type: length, required: true, description: depth of the catch}
      - {name: force, type: number, default: 20.0, description: "the push (N) that bends the hook past its catch"}
  - id: snap-recess
    description: the recess or edge a snap hook catches
    surface_classes: [PL, NC]
    parameters:
      - {name: width, type: length, required: true, description: width of the recess}
      - {name: undercut, type: length, required: true, description: depth of the catch}
  - id: bayonet-pin
    description: a bayonet's pin, pushed down its slot's entry and twisted along it under its overhang
    surface_classes: [PC]
    parameters:
      - {name: twist, type: angle, required: true, description: "the turn from the entry to the lock, degrees, counterclockwise about the way out"}
      - {name: width, type: length, required: true, description: the pin's diameter}
  - id: bayonet-slot
    description: the overhang of a bayonet's slot that holds its pin (its face over the pin carries it)
    surface_classes: [PL, NC]
    parameters:
      - {name: twist, type: angle, required: true, description: "the turn from the entry to the lock, degrees, counterclockwise about the way out"}
      - {name: width, type: length, required: true, description: the slot's width across the pin}
  - id: gear
    description: a spur gear's toothed rim, as its pitch cylinder
    surface_classes: [PC, NC]
    # Teeth recovered from a mesh (docs/cad.md) are a gear without a word in
    # the scene: the module from the tips, the count from the teeth.
    measured:
      from: gear
      when: {external: true}
      parameters: {module: module, teeth: teeth}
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
  - id: bayonet
    description: a bayonet's pin locks under a slot of its twist
    between: [bayonet-pin, bayonet-slot]
    equal:
      - {parameter: twist, relative_tolerance: 0.02}
  - id: gear-mesh
    description: >-
      two spur gears mesh when module and pressure angle agree and their axes
      lie parallel at the centre distance, half the module times both counts
      (half a percent more or less: a centre distance a tenth of a module wide
      gives the backlash of ordinary gear boxes)
    between: [gear, gear]
    equal:
      - {parameter: module, relative_tolerance: 0.001}
      - {parameter: pressure_angle, relative_tolerance: 0.001}
    axes:
      parallel_deg: 0.5
      distance: a_module * (a_teeth + b_teeth) / 2
      relative_tolerance: 0.005
