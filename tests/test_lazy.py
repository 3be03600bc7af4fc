"""Names of a package loaded on first use (fcgrasp.lazy)."""

import subprocess
import sys

import pytest


def test_a_lazy_name_loads_its_module_on_first_use_only():
    # in a fresh process: importing the package loads none of its heavy modules
    code = ("import sys, fcgrasp.io as io\n"
            "assert 'fcgrasp.io.video' not in sys.modules\n"
            "w = io.VideoWriter\n"
            "assert 'fcgrasp.io.video' in sys.modules and io.__dict__['VideoWriter'] is w\n"
            "assert 'VideoWriter' in dir(io) and 'open_frames' in dir(io)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_an_unknown_name_is_an_attribute_error_naming_the_package():
    import fcgrasp.batch

    with pytest.raises(AttributeError, match="module 'fcgrasp.batch' has no attribute 'nope'"):
        fcgrasp.batch.nope
    assert not hasattr(fcgrasp.batch, "engine_of_nothing")
