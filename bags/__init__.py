"""bags: recording, inspecting, comparing, replaying and plotting MCAP runs.

Owns the rosbag2-layout MCAP writer and reader (:mod:`.writer`, :mod:`.reader`,
:mod:`.schema`), the recording session shared by the live recorder and the headless bag
(:mod:`.recording`), the ROS recorder node (:mod:`.recorder`, ``bag_record``), ``bag_info``
(:mod:`.info`), ``bag_diff`` (:mod:`.compare`), ``bag_replay`` (:mod:`.replay`) and
``bag_plot`` (:mod:`.plot`, :mod:`.series`).  In DESIGN §8 it sits with the ROS plumbing,
above the messages and below the runs; no controller imports it.
"""
