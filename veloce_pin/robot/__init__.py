"""The robot: kinematics (IK, FK, J_m of eq. (1)), the URDF tree + loop closures in Pinocchio, drawing."""
