# The Franka Emika hand, simplified to three boxes for the collision checks of
# grasp choice and path planning: two fingers and the palm. Lengths in mm.
# The tool centre point is the point between the fingertips (the grasp point of
# scene files); its z axis points from the palm toward the fingertips.
kind: gripper
grippers:
  - id: franka-hand
    description: Franka Emika Panda hand with its standard fingers
    finger: {thickness: 8, width: 16, length: 45}
    tip_depth: 0
    palm: {size: [90, 30, 25]}
    stroke: 80
    default_opening: 40
    tcp_offset: 103.4
    closing_force: 70
    contact_force: 10
    wrist_turn_deg: 170
