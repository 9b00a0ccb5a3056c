"""The help of ``drake-wmr``: each default once, the built-in scenarios and
specs as they ship, and ``paper`` saying what it runs."""

import os
import re

import pytest

import drake_wmr.study
from drake_wmr.cli import main
from drake_wmr.scenario import BUILT_IN, PAPER_STUDY
from drake_wmr.sweep_spec import BUILT_IN_SPECS

PACKAGE = os.path.dirname(os.path.abspath(drake_wmr.study.__file__))
COMMANDS = ("paper", "run", "show", "sweep", "bench")


def help_text(argv, capsys):
    """What ``drake-wmr ARGV --help`` prints."""
    with pytest.raises(SystemExit) as caught:
        main([*argv, "--help"])
    assert caught.value.code == 0
    return capsys.readouterr().out


def entries(text):
    """{option or positional: its help, on one line} of a help text."""
    found, name = {}, None
    for line in text.splitlines():
        start = re.match(r"^  (\S.*?)(?:  +(\S.*))?$", line)
        if start and not line.startswith("   "):
            flags = [flag.split(" ")[0] for flag in start.group(1).split(", ")]
            name = next((f for f in flags if f.startswith("--")), flags[0])
            found[name] = start.group(2) or ""
        elif name and line.startswith("   ") and line.strip():
            found[name] = f"{found[name]} {line.strip()}".strip()
        else:
            name = None
    return found


def shipped(folder):
    """The names of the YAML files in a folder of the package."""
    names = os.listdir(os.path.join(PACKAGE, folder))
    return {n[: -len(".yaml")] for n in names if n.endswith(".yaml")}


def listed(help_line, after):
    """The names listed after ``after`` in a help line ("a, b or c")."""
    tail = help_line.split(after, 1)[1]
    return re.split(r", | or | and ", tail.strip().rstrip(")"))


def test_the_registries_are_what_ships():
    assert set(BUILT_IN) == shipped("scenarios")
    assert set(BUILT_IN_SPECS) == shipped("sweeps")
    assert set(PAPER_STUDY) < set(BUILT_IN)


@pytest.mark.parametrize("command", ["run", "show"])
def test_run_and_show_list_every_built_in_scenario(command, capsys):
    help_line = entries(help_text([command], capsys))["scenario"]
    names = listed(help_line, "a built-in one:")
    assert names == list(BUILT_IN) and set(names) == shipped("scenarios")


def test_bench_and_sweep_list_the_built_ins(capsys):
    bench = entries(help_text(["bench"], capsys))["--scenario"]
    assert set(listed(bench.split(")")[0], "(")) == shipped("scenarios")
    spec = entries(help_text(["sweep"], capsys))["spec"]
    assert set(listed(spec, "a built-in spec:")) == shipped("sweeps")


@pytest.mark.parametrize("command", [(), *((c,) for c in COMMANDS)])
def test_each_default_is_printed_once(command, capsys):
    printed = help_text(list(command), capsys)
    found = entries(printed)
    assert found, "no options parsed"
    # A --x / --no-x pair says which one is the default, even when it is off.
    pairs = {f"--{name}" for name in re.findall(r"\[--([\w-]+) \| --no-\1\]", printed)}
    for name, text in found.items():
        assert text.count("(default") <= 1, f"{name}: {text}"
        for unset in ("None", "[]") if name in pairs else ("None", "False", "[]"):
            assert f"(default: {unset})" not in text, f"{name}: {text}"


@pytest.mark.parametrize(
    ("command", "option", "default"),
    [
        ("paper", "--jobs", "the number of CPUs"),
        ("paper", "--duration", "the scenario's"),
        ("paper", "--plant", "both"),
        ("paper", "--out", "drake_wmr_study"),
        ("paper", "--ablation", "True"),
        ("run", "--ablation", "False"),
        ("run", "--controller", "all of its `controllers`"),
        ("sweep", "--workers", "the number of CPUs"),
        ("sweep", "--out", "drake_wmr_sweep_<spec name>"),
        ("sweep", "--format", "parquet"),
        ("bench", "--duration", "5.0"),
    ],
)
def test_a_default_said_in_words_or_as_its_value(command, option, default, capsys):
    text = entries(help_text([command], capsys))[option]
    assert text.count("(default") == 1 and f"(default: {default})" in text


def test_paper_help_names_what_paper_runs(monkeypatch, capsys):
    text = " ".join(help_text(["paper"], capsys).split())
    says = re.search(
        r"Default: the paper's study, the built-in scenarios (.+?) \(of", text
    )
    assert says, text
    named = re.split(r", | and ", says.group(1))
    assert "on both plants" in text

    ran = {}

    class Stop(Exception):
        pass

    def run_study(scenarios, plants, out, **options):
        ran["scenarios"] = [scenario.name for scenario in scenarios]
        ran["plants"] = plants
        raise Stop

    monkeypatch.setattr(drake_wmr.study, "run_study", run_study)
    assert main(["paper"]) == 1  # the Stop, reported as one line
    assert "Stop" in capsys.readouterr().err
    assert ran == {"scenarios": named, "plants": ["contact", "ideal"]}
    assert named == list(PAPER_STUDY) and len(named) < len(BUILT_IN)
