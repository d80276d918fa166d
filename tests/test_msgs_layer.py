"""msgs_py's messages layer (DESIGN §8, layer 2) runs without rclpy and generated classes."""

import subprocess
import sys

PURE = ("msgs_py.topics", "msgs_py.records", "msgs_py.codecs", "msgs_py.cdr", "msgs_py.msgdef",
        "msgs_py.timing", "msgs_py.sync", "msgs_py.ros_env", "msgs_py.errors")

_CHILD = """
import importlib, sys
for m in sys.argv[1:]:
    importlib.import_module(m)
import msgs_py.codecs as C
C.decode_odometry(C.encode_odometry(1.0, (1, 2, 3), (0.1, 0.2, 0.3), (0, 0, 0), (0, 0, 0)))
C.decode_fsm_status(C.encode_fsm_status(1.0, "STANDBY", "x", 0.0, {}))
ros = sorted(n for n in sys.modules if n.split(".")[0] == "rclpy" or n == "msgs_py.ros" or n.startswith("msgs_py.ros.")
             or n.endswith("_msgs") or n.split(".")[0] in ("builtin_interfaces", "rosgraph_msgs"))
print(" ".join(ros))
"""


def test_messages_layer_imports_no_rclpy_and_no_message_classes():
    out = subprocess.run([sys.executable, "-c", _CHILD, *PURE], capture_output=True, text=True, check=True)
    assert out.stdout.split() == []
