"""revolt_sim_node: the ReVolt ship–crane–wire–spreader simulator (pure model + ROS 2 node)."""
