"""The robot side: gripper and grasp choice, programs from recognised steps, renderers."""
