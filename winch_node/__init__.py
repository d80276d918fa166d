"""winch_node"""
