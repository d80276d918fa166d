"""Shared pieces of the test suite, importable as ``helpers.<module>`` from every test.

``pyproject.toml`` puts ``tests/`` on ``sys.path`` (``[tool.pytest.ini_options] pythonpath``),
so the package is found the same way from ``make test``, ``make test-fast`` and
``pytest tests/test_x.py``, whatever the import mode.  Test modules import from here (or use the
fixtures in ``conftest.py``), never from another test module or from ``conftest``;
``tests/test_suite_shape.py`` checks that.

- :mod:`helpers.physics`: independent reference computations for the physics tests.
- :mod:`helpers.plant`: parameter set-ups for plant tests (a container under the spreader).
- :mod:`helpers.bags`: recording synthetic runs into bags without a ROS graph.
- :mod:`helpers.ros`: spinning an executor until a condition holds.
- :mod:`helpers.fault_loop`: plant + the three tick adapters stepped in lockstep order.
- :mod:`helpers.suite_shape`: the check that no test module imports another.
"""
