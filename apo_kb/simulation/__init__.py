"""Execution of robot programs in pybullet, and the loop closed by recognising
what the execution produced (issue 8). pybullet is imported only here, and only
when a simulation starts."""
