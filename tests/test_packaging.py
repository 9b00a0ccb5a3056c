"""The wheel holds the systems subpackage, the URDF and package.xml."""

import fnmatch
import os
import shutil
import subprocess
import sys
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Not part of the project: the environment, history, caches and the outputs of
# earlier builds and runs (see .gitignore). Skipped at the top of the checkout.
_NOT_COPIED_AT_ROOT = {
    ".venv",
    ".git",
    ".ruff_cache",
    ".pytest_cache",
    "build",
    "dist",
    "out",
    "drake_wmr_study",
}
# Skipped at any depth.
# Built extensions are not copied: the wheel build must compile its own.
_NOT_COPIED_ANYWHERE = ("__pycache__", "*.egg-info", "*.npz", "*.so", "*.c")


def test_import_paths_resolve_into_repository_layout():
    import drake_wmr.systems.robot_state as module

    path = os.path.realpath(module.__file__)
    assert path == os.path.join(ROOT, "systems", "robot_state.py")


def test_wheel_contents(tmp_path):
    # setuptools writes build/ and drake_wmr.egg-info/ beside pyproject.toml,
    # so the wheel is built from a copy; the checkout must stay as it was.
    before = _checkout_state()
    project = tmp_path / "project"
    # symlinks=True keeps drake_wmr/systems -> ../systems and drake_wmr/urdf
    # -> ../urdf as links, the layout the wheel is built from.
    shutil.copytree(ROOT, project, symlinks=True, ignore=_not_copied)
    assert os.path.islink(project / "drake_wmr" / "systems")
    assert os.path.islink(project / "drake_wmr" / "urdf")
    wheels = tmp_path / "wheels"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(wheels),
            str(project),
        ],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    (wheel,) = [p for p in os.listdir(wheels) if p.endswith(".whl")]
    names = set(zipfile.ZipFile(wheels / wheel).namelist())
    assert "drake_wmr/systems/__init__.py" in names
    assert "drake_wmr/systems/robot_state.py" in names
    assert "drake_wmr/urdf/wmr.urdf" in names
    assert "drake_wmr/urdf/package.xml" in names
    assert any(n.endswith("entry_points.txt") for n in names)
    sources = {
        n[: -len(".py")]
        for n in names
        if n.startswith("drake_wmr/systems/kernels/") and n.endswith(".py")
    }
    compiled = {n.split(".")[0] for n in names if n.endswith(".so")}
    # Every kernel ships as its source (the interpreted form) and its .pxd.
    assert "drake_wmr/systems/kernels/loop" in sources
    assert {
        n + ".pxd" for n in sources - {"drake_wmr/systems/kernels/__init__"}
    } <= names
    if os.environ.get("DRAKE_WMR_REQUIRE_COMPILED") == "1":
        # ... and compiled by Cython from that source.
        assert sources - {"drake_wmr/systems/kernels/__init__"} <= compiled, compiled
    assert _checkout_state() == before


def _not_copied(directory: str, names: list[str]) -> set[str]:
    """The ``ignore`` of ``shutil.copytree``: the names in ``directory`` to skip."""
    skipped = {
        name
        for name in names
        if any(fnmatch.fnmatch(name, pattern) for pattern in _NOT_COPIED_ANYWHERE)
    }
    if os.path.samefile(directory, ROOT):
        skipped |= _NOT_COPIED_AT_ROOT & set(names)
    return skipped


def _checkout_state() -> tuple[str, dict[str, tuple[int, int]]]:
    """``git status --porcelain`` of the checkout, and its build outputs.

    The build outputs (build/, *.egg-info/) are git-ignored, so git status
    alone does not see them rewritten; their files' mtimes and sizes do.
    """
    status = subprocess.run(
        ["git", "status", "--porcelain"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    outputs = {}
    for top in os.listdir(ROOT):
        if top == "build" or top.endswith(".egg-info"):
            for directory, _, files in os.walk(os.path.join(ROOT, top)):
                for name in files:
                    path = os.path.join(directory, name)
                    info = os.lstat(path)
                    outputs[os.path.relpath(path, ROOT)] = (
                        info.st_mtime_ns,
                        info.st_size,
                    )
    return status, outputs
