"""The modules each ``drake-wmr`` command loads: only what it uses.

Each command runs in a fresh interpreter (``cli.main`` as the console entry
point calls it), which then writes the names in ``sys.modules`` to a file.
"""

import json
import subprocess
import sys

import pytest

#: Run ``cli.main(argv)``, then write the loaded modules to a file.
RECORD = """
import json, sys
from drake_wmr import cli
argv, path = json.loads(sys.argv[1]), sys.argv[2]
try:
    code = cli.main(argv)
except SystemExit as done:
    code = done.code
with open(path, "w") as handle:
    json.dump({"code": code, "modules": sorted(sys.modules)}, handle)
"""

#: Heavy libraries no command loads unless it needs them.
HEAVY = ("dask", "distributed", "pandas", "pyarrow", "matplotlib", "scipy")
#: The application modules behind paper, run, sweep and bench.
STUDY_AND_SWEEP = (
    "drake_wmr.bench",
    "drake_wmr.plots",
    "drake_wmr.replay",
    "drake_wmr.report",
    "drake_wmr.study",
    "drake_wmr.sweep",
    "drake_wmr.sweep_bench",
    "drake_wmr.sweep_report",
    "drake_wmr.sweep_store",
)


def loaded(argv, tmp_path):
    """(exit status, the top-level packages and the drake_wmr modules loaded)."""
    path = tmp_path / "modules.json"
    subprocess.run(
        [sys.executable, "-c", RECORD, json.dumps(argv), str(path)],
        capture_output=True,
        check=True,
        cwd=tmp_path,
    )
    record = json.loads(path.read_text())
    modules = record["modules"]
    packages = {name.split(".")[0] for name in modules}
    ours = {name for name in modules if name.startswith("drake_wmr")}
    return record["code"], packages, ours


@pytest.mark.parametrize(
    "argv",
    [
        ["--help"],
        ["--version"],
        [],
        *(
            [command, "--help"]
            for command in ("paper", "run", "show", "sweep", "bench")
        ),
        ["paper", "--plant", "wooden"],
        ["run"],
        ["bench", "--duration", "-1"],
    ],
)
def test_help_version_and_argument_errors_load_no_library(argv, tmp_path):
    code, packages, ours = loaded(argv, tmp_path)
    assert code in (0, 2)
    assert not packages & {"pydrake", "numpy", *HEAVY}, sorted(packages)
    assert ours == {"drake_wmr", "drake_wmr.cli", "drake_wmr.catalog"}


def test_show_loads_the_scenarios_but_no_study_sweep_or_plotting(tmp_path):
    code, packages, ours = loaded(["show", "field"], tmp_path)
    assert code == 0
    assert {"pydrake", "numpy"} <= packages and "drake_wmr.scenario" in ours
    assert not packages & set(HEAVY), sorted(packages & set(HEAVY))
    assert not ours & set(STUDY_AND_SWEEP), sorted(ours & set(STUDY_AND_SWEEP))


def test_a_command_loads_what_it_uses(tmp_path):
    # The control arm: the recorder sees a heavy import when one happens.
    code, packages, ours = loaded(["sweep", "no_such_spec.yaml"], tmp_path)
    assert code == 2
    assert "drake_wmr.sweep" in ours and {"dask", "distributed"} <= packages
