kind: scene
description: 'a cap locked on its cup by a bayonet: pushed down its two slots, twisted 30 degrees along them until its pins sit under their overhangs'
units: {length: mm}
manipulated: cap
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: part-table
    fixed: true
    role: part-table
    shape: {box: {size: [200, 200, 20]}}
    pose: {position: [300, 0, -10]}
  - id: cup
    fixed: true
    # a cup of radius 20 (wall 5 thick), 30 high, with two L-shaped slots
    # through its wall: a leg 6 wide down from the rim at +x and -x, and from
    # its foot a leg 6 high running 30 degrees round counterclockwise
    shape:
      difference:
        - {cylinder: {radius: 20, height: 30, segments: 96}, name: wall, pose: {position: [0, 0, 15]}}
        - {cylinder: {radius: 15, height: 30, segments: 96}, name: bore, pose: {position: [0, 0, 20]}}
        - {box: {size: [8, 6, 13]}, name: entry-right, pose: {position: [17.5, 0, 24.5]}}
        - {box: {size: [8, 6, 13]}, name: entry-left, pose: {position: [-17.5, 0, 24.5]}}
        - {box: {size: [8, 15, 6]}, name: lock-right, pose: {position: [16.9, 4.53, 21], rpy: [0, 0, 15]}}
        - {box: {size: [8, 15, 6]}, name: lock-left, pose: {position: [-16.9, -4.53, 21], rpy: [0, 0, 15]}}
    features:
      - {surface: lock-right.+z, properties: {bayonet-slot: {twist: 30, width: 6}}}
      - {surface: lock-left.+z, properties: {bayonet-slot: {twist: 30, width: 6}}}
  - id: cap
    # a lid of radius 24 with a grip, a skirt of radius 14.9 into the bore and
    # two pins of radius 2.5 out of the skirt, their tops 6 under the lid
    shape:
      union:
        - {cylinder: {radius: 24, height: 4, segments: 96}, name: lid, pose: {position: [0, 0, 2]}}
        - {box: {size: [30, 12, 12]}, name: grip, pose: {position: [0, 0, 10]}}
        - {cylinder: {radius: 14.9, height: 11, segments: 96}, name: skirt, pose: {position: [0, 0, -5.5]}}
        - {cylinder: {radius: 2.5, height: 6, segments: 48}, name: pin-right, pose: {position: [16.5, 0, -8.5], rpy: [0, 90, 0]}}
        - {cylinder: {radius: 2.5, height: 6, segments: 48}, name: pin-left, pose: {position: [-16.5, 0, -8.5], rpy: [0, 90, 0]}}
    pose: {position: [0, 0, 30], rpy: [0, 0, 30]}
    features:
      - {surface: pin-right, properties: {bayonet-pin: {twist: 30, width: 5}}}
      - {surface: pin-left, properties: {bayonet-pin: {twist: 30, width: 5}}}
    grasps:
      - {name: grip, position: [0, 0, 10], approach: [0, 0, 1], closing: [0, 1, 0], opening: 30}
