# The default robot cell of `apo-kb simulate`: a Franka Emika Panda from
# pybullet_data beside the table of the shipped scenes. Lengths in mm and
# angles in degrees, in the scenes' world frame; a user's own cell is a copy of
# this file with its own base pose (`apo-kb simulate DEMO --cell my_cell.yaml`).
kind: cell
id: panda
description: Franka Emika Panda on the floor beside the assembly table, facing -y
robot:
  urdf: franka_panda/panda.urdf        # in pybullet_data, or below this file's folder (or APO_KB_ROOTS)
  base: {position: [200, 420, 0], rpy: [0, 0, -90]}
  # Its link 11 (panda_grasptarget) lies between the fingertips; the TCP's x (the
  # closing direction) is the hand's y, so the TCP is the link turned 90 degrees about z (its pose in the link frame).
  tcp_link: 11
  tcp_in_link: {rpy: [0, 0, 90]}
  # The hand's collision boxes come from the gripper file (grippers/franka_hand.yaml):
  # the links whose collision shapes are replaced, the finger joints, the TCP joint.
  hand:
    links: [panda_hand, panda_leftfinger, panda_rightfinger]
    finger_joints: [panda_finger_joint1, panda_finger_joint2]
    tcp_joint: panda_grasptarget_hand
  arm_joints: [0, 1, 2, 3, 4, 5, 6]
  finger_joints: [9, 10]
  # A pose with the hand down over the table: the seed of inverse kinematics.
  rest_joints_deg: [0, -30, 0, -140, 0, 110, 45]
  joint_speed_deg_s: 40
  ik_tolerance_mm: 0.1
physics:
  time_step_s: 0.004166666666666667    # 240 Hz, pybullet's default
  # From a part's first turn in its thread to its step's end (the thread is not
  # simulated; the part meets only the fingers): 120 Hz, six times finer than the
  # coarsest tried that still ran the M8 and M12 nuts home (20 Hz, 0.23 degrees off).
  thread_time_step_s: 0.008333333333333333
  density_kg_m3: 1200                  # parts without a mass are plastic
  min_mass_kg: 0.05                    # lighter parts jitter in the fingers (pybullet's solver)
  friction: 1.0                        # parts and fingers (Coulomb)
  # The fixed objects'; pybullet multiplies the two bodies' coefficients, so a part
  # slides on the table at 1.0 * 0.7. At 1.0 a block dragged along a floor by its
  # top self-locks (friction above length / (2 x grasp height): the U channel's
  # block, 40 long held 22 up, above 0.91) and jammed short of its end stop; at
  # 0.5 a peg picked up from the table came up 0.4 degrees askew and jammed in its hole.
  fixed_friction: 0.7
  rolling_friction_mm: 0.1             # rolling resistance of the fixed objects (lever): a bar on a table rolled away by itself without it
  clearance_mm: 0.1                    # a moved part's collision shape is this much smaller
  fit_hold_n: 5                        # a zero-clearance fit's friction: holds a part let go in it (3d-e)
  first_grip_n: 2                      # the fingers close gently until both touch: at 70 N the first one tipped a part standing on the table a degree
  settle_s: 0.5                        # time at rest after a release
grasp: friction                        # the fingers hold the part; attach: a rigid constraint (fallback)
