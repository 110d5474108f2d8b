# A UFACTORY xArm 6 (a six-joint arm of a UR5e's class: 700 mm reach, 5 kg payload)
# beside the table of the shipped scenes, in the Panda cell's place, with a parallel
# hand built on its flange from the gripper file (grippers/franka_hand.yaml: the
# programs' own gripper). The arm's URDF and meshes are UFACTORY's xarm_ros
# description (BSD-3-Clause), as pybullet_data ships them: xarm/xarm6_robot.urdf.
# Lengths in mm and angles in degrees, in the scenes' world frame.
kind: cell
id: xarm6
description: UFACTORY xArm 6 with a parallel hand on the floor beside the assembly table, facing -y
robot:
  urdf: xarm/xarm6_robot.urdf          # in pybullet_data, or below this file's folder (or APO_KB_ROOTS)
  base: {position: [200, 420, 0], rpy: [0, 0, -90]}
  # The arm has no hand: one is built on its flange (link6), fingers sliding along
  # the hand's y, so the TCP (x the closing direction) is the hand turned 90 degrees about z.
  hand: {mount: link6}
  tcp_link: apo_tcp
  tcp_in_link: {rpy: [0, 0, 90]}
  arm_joints: [joint1, joint2, joint3, joint4, joint5, joint6]
  finger_joints: [apo_finger_left_joint, apo_finger_right_joint]
  # A pose with the hand down over the table: the seed of inverse kinematics.
  rest_joints_deg: [0, 0, -60, 0, 60, 0]
  joint_speed_deg_s: 40
  ik_tolerance_mm: 0.1
physics:
  time_step_s: 0.004166666666666667
  # From a part's first turn in its thread to its step's end (the thread is not
  # simulated; the part meets only the fingers): 120 Hz, six times finer than the
  # coarsest tried that still ran the M8 and M12 nuts home (20 Hz, 0.23 degrees off).
  thread_time_step_s: 0.008333333333333333
  density_kg_m3: 1200
  min_mass_kg: 0.05
  friction: 1.0
  fixed_friction: 0.7
  rolling_friction_mm: 0.1
  clearance_mm: 0.1
  fit_hold_n: 5
  first_grip_n: 2
  settle_s: 0.5
grasp: friction
