"""fsm_node"""
