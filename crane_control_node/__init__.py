"""crane_control_node"""
