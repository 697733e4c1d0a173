"""Shared set-up of the Python module's tests (run by ctest: tests/CMakeLists.txt, python_tests).

The module is imported from PYTHONPATH (the build tree's python/ folder). Runs are kept short:
SHORT is a 0.6 s cut of the wood contact that starts the motion at once, 5 mm before the touch."""
import os
import shutil
import tempfile

import pytest

import refshape

WOOD = os.path.join(refshape.data_dir(), "scenarios", "wood_contact.yaml")
HUMAN = os.path.join(refshape.data_dir(), "scenarios", "human_contact.yaml")
# Starts 5 mm before the touch (at s_y = -0.003), which comes at about 0.33 s; no poses.
SHORT = {"duration": 0.6, "trajectory.hold": 0.0, "trajectory.start": [-0.852, 0.002, 0.501],
         "record.pose_rate": 0}


@pytest.fixture
def tmpdir_path():
    d = tempfile.mkdtemp(prefix="refshape-pytest-")
    yield d
    shutil.rmtree(d, ignore_errors=True)
