"""msgs_py"""
