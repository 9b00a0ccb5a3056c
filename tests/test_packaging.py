"""The wheel holds the systems subpackage, the URDF and package.xml."""

import os
import subprocess
import sys
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_import_paths_resolve_into_repository_layout():
    import drake_wmr.systems.robot_state as module

    path = os.path.realpath(module.__file__)
    assert path == os.path.join(ROOT, "systems", "robot_state.py")


def test_wheel_contents(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(tmp_path),
            ROOT,
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    (wheel,) = [p for p in os.listdir(tmp_path) if p.endswith(".whl")]
    names = set(zipfile.ZipFile(tmp_path / wheel).namelist())
    assert "drake_wmr/systems/__init__.py" in names
    assert "drake_wmr/systems/robot_state.py" in names
    assert "drake_wmr/urdf/wmr.urdf" in names
    assert "drake_wmr/urdf/package.xml" in names
    assert any(n.endswith("entry_points.txt") for n in names)
