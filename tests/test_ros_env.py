"""msgs_py.ros_env: the environment that isolates a run."""

import os
import sys

from msgs_py import ros_env

from helpers.ros import process_gone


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


def test_a_child_that_asked_to_die_with_its_parent_does_when_the_parent_is_killed(tmp_path):
    """What loading_run's children do at their start (ros_env.die_with_parent): SIGKILL the
    parent and the child gets SIGTERM; a child started without the variable is left alone."""
    import signal
    import subprocess
    child = ("import sys, time; from msgs_py import ros_env; sys.stdout.write(f\"{ros_env.die_with_parent()}\\n\"); "
             "sys.stdout.flush(); time.sleep(60)")
    parent = (f"import os, subprocess, sys, time\n"
              f"env = dict(os.environ, {ros_env.PARENT_PID_ENV}=str(os.getpid()))\n"
              f"asked = subprocess.Popen([sys.executable, '-c', {child!r}], env=env, stdout=sys.stdout)\n"
              f"plain = subprocess.Popen([sys.executable, '-c', {child!r}], stdout=sys.stdout)\n"
              f"print(asked.pid, plain.pid, flush=True)\n"
              f"time.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, "-c", parent], stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    plain = None
    try:
        asked, plain = map(int, proc.stdout.readline().split())
        answers = sorted(proc.stdout.readline().strip() for _ in range(2))
        assert answers == ["False", "True"], answers
        proc.kill()
        proc.wait(10)
        assert process_gone(asked, 5.0), "the child that asked was not signalled when its parent died"
        assert not process_gone(plain, 0.5), "the child that did not ask died with its parent"
    finally:
        proc.kill()
        if plain is not None:
            try:
                os.kill(plain, signal.SIGKILL)
            except OSError:
                pass


def test_a_child_whose_parent_is_already_gone_ends_at_once():
    """The launcher died between the fork and the child's prctl: the child is someone else's."""
    import subprocess
    env = dict(os.environ, **{ros_env.PARENT_PID_ENV: "1"})      # not this child's parent
    out = subprocess.run([sys.executable, "-c", "from msgs_py import ros_env; ros_env.die_with_parent(); "
                          "import time; time.sleep(30)"], env=env, timeout=30)
    assert out.returncode == -15
