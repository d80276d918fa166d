"""msgs_py.ros_env: the environment that isolates a run."""

import os
import sys

from msgs_py import ros_env


def test_isolated_env_is_localhost_only_with_random_domain():
    env = ros_env.isolated_ros_env(base={"ROS_LOCALHOST_ONLY": "1", "ROS_DOMAIN_ID": "0"})
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert "ROS_LOCALHOST_ONLY" not in env  # deprecated in Jazzy, warns if set
    assert env["ROS_STATIC_PEERS"] == ""
    assert ros_env.DOMAIN_ID_MIN <= int(env["ROS_DOMAIN_ID"]) <= ros_env.DOMAIN_ID_MAX
    assert sys.prefix in env["AMENT_PREFIX_PATH"].split(os.pathsep)


def test_given_domain_id_is_used_and_checked():
    assert ros_env.isolated_ros_env(42, base={})["ROS_DOMAIN_ID"] == "42"
    try:
        ros_env.isolated_ros_env(300, base={})
    except ValueError as exc:
        assert "300" in str(exc)
    else:
        raise AssertionError("domain id 300 accepted")


def test_random_domain_ids_spread():
    # 200 draws from 101 values: all equal has probability 101**-199, i.e. never.
    assert len({ros_env.random_domain_id() for _ in range(200)}) > 1


def test_ament_prefix_prepended_once():
    env = {"AMENT_PREFIX_PATH": "/opt/x"}
    ros_env.ensure_ament_prefix(env)
    ros_env.ensure_ament_prefix(env)
    assert env["AMENT_PREFIX_PATH"].split(os.pathsep) == [sys.prefix, "/opt/x"]


def test_package_import_sets_ament_prefix():
    import msgs_py  # noqa: F401
    assert sys.prefix in os.environ["AMENT_PREFIX_PATH"].split(os.pathsep)
