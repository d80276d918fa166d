"""msgs_py.topics: the DESIGN §5 contract and the debug topics."""

import pytest

from msgs_py import msgdef, topics
from msgs_py.ros import message_class

#: DESIGN §5, copied verbatim: the contract the table must honour.
DESIGN_TOPICS = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/revolt/odom": "nav_msgs/msg/Odometry",
    "/crane/joint_states": "sensor_msgs/msg/JointState",
    "/crane/tip": "geometry_msgs/msg/PointStamped",
    "/spreader/odom": "nav_msgs/msg/Odometry",
    "/winch/state": "sensor_msgs/msg/JointState",
    "/loading/target": "geometry_msgs/msg/PointStamped",
    "/fsm/state": "std_msgs/msg/String",
    "/crane/joint_rate_cmd": "sensor_msgs/msg/JointState",
    "/winch/speed_cmd": "sensor_msgs/msg/JointState",
    "/visualization/markers": "visualization_msgs/msg/MarkerArray",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def test_design_topics_present_with_their_types():
    for name, type_name in DESIGN_TOPICS.items():
        assert topics.TOPICS[name].type_name == type_name, name


@pytest.mark.parametrize("spec", list(topics.TOPICS.values()), ids=lambda s: s.name)
def test_every_type_is_installed_and_parses(spec):
    cls = message_class(spec)
    assert cls.__name__ == spec.type_name.split("/")[-1]
    d = msgdef.load_msgdef(spec.type_name)
    assert d.fields or spec.type_name == "std_msgs/msg/Empty"   # Empty has no fields by definition
    assert spec.name.startswith("/") and spec.doc


def test_latched_topics_are_transient_local_and_others_volatile():
    latched = {n for n, s in topics.TOPICS.items() if s.qos.transient_local}
    assert {"/loading/target", "/fsm/state"} <= latched
    for name in ("/revolt/odom", "/crane/joint_rate_cmd", "/clock"):
        spec = topics.TOPICS[name]
        assert spec.qos.reliable and not spec.qos.transient_local and spec.qos.depth <= 10


def test_qos_profile():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    from msgs_py.ros import qos_profile
    p = qos_profile(topics.LATCHED)
    assert qos_profile(topics.FSM_STATE) == p
    assert p.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert p.reliability == ReliabilityPolicy.RELIABLE and p.depth == 1


def test_unknown_topic_error_names_it():
    with pytest.raises(KeyError, match="/nope"):
        topics.topic("/nope")


def test_topic_table_lists_every_topic_and_service():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "msgs_py.topics"], capture_output=True, text=True, check=True).stdout
    rows = [r for r in out.splitlines() if r.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == list(topics.TOPICS) + list(topics.SERVICES)
    assert "| `/fsm/status` | diagnostic_msgs/msg/DiagnosticArray | fsm_node | reliable, depth 10 |" in out
