"""Controller logic that more than one controller uses (DESIGN §8, layer 3).

Owns what the crane controller, the winch controller and the supervisor share, so that
none of them imports another: PID, the damped 3x3 inverse, the crane's inverse kinematics,
the point-to-point quintic, the transport planner, and the controller profile (the
resolved parameter set every tick is built from).  Pure logic: no rclpy.
"""
