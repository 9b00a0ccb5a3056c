"""Every public system and controller entry is documented; the README's code runs."""

import math
import os

import pytest

import drake_wmr.systems as systems
from drake_wmr.controllers import controller_types

DOCS = os.path.join(os.path.dirname(os.path.dirname(__file__)), "docs", "systems.md")


@pytest.mark.parametrize("name", systems.__all__)
def test_public_name_has_docstring_and_docs_entry(name):
    obj = getattr(systems, name)
    assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
    with open(DOCS, encoding="utf-8") as handle:
        assert f"`{name}" in handle.read(), f"{name} missing from docs/systems.md"


README = os.path.join(os.path.dirname(os.path.dirname(__file__)), "README.md")


def _python_blocks(path):
    blocks, current = [], None
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            if current is None and line.strip() == "```python":
                current = []
            elif current is not None and line.strip() == "```":
                blocks.append("".join(current))
                current = None
            elif current is not None:
                current.append(line)
    return blocks


#: A block that names a plant runs on each: ``ContactPlant()  # or
#: IdealPlant()`` and ``!ContactPlant {}  # or !IdealPlant {}``.
PLANTS = {
    "contact": {},
    "ideal": {"ContactPlant()": "IdealPlant()", "!ContactPlant {}": "!IdealPlant {}"},
}


def _on_plant(code, plant):
    """``code`` with its plant replaced by ``plant``'s on each line whose
    comment offers it (``... ContactPlant())  # or IdealPlant()``)."""
    lines = []
    for line in code.splitlines(keepends=True):
        for old, new in PLANTS[plant].items():
            if f"  # or {new}" in line:
                line = line.replace(old, new, 1).replace(f"  # or {new}", "")
        lines.append(line)
    return "".join(lines)


def _cases():
    cases = []
    for index, code in enumerate(_python_blocks(README)):
        names_a_plant = any(f"  # or {new}" in code for new in PLANTS["ideal"].values())
        for plant in PLANTS if names_a_plant else ["contact"]:
            cases.append((index, plant))
    return cases


@pytest.mark.parametrize("index, plant", _cases())
def test_readme_python_blocks_run_as_written(index, plant, capsys):
    written = _python_blocks(README)[index]
    code = _on_plant(written, plant)
    assert (code != written) == (plant == "ideal")  # the plant was swapped
    exec(compile(code, f"README.md block {index}", "exec"), {"__name__": "readme"})


def test_readme_blocks_name_both_plants():
    """The diagram and the fused-loop blocks each run on both plants."""
    assert [plant for _, plant in _cases()].count("ideal") >= 2


@pytest.mark.parametrize("plant", PLANTS)
def test_readme_diagram_tracks_the_circle(plant, capsys):
    # The "own diagram" block simulates 2 s of BEL-TSMC on the contact robot
    # from a quarter of the paper's offset: by then it is on the reference
    # circle. Check the printed pose is within 5 cm of that circle.
    blocks = [b for b in _python_blocks(README) if "Simulator(" in b]
    assert blocks, "the README has no block that simulates"
    exec(compile(_on_plant(blocks[0], plant), "README.md", "exec"), {})
    printed = capsys.readouterr().out
    x = float(printed.split("x = ")[1].split(" m")[0])
    y = float(printed.split("y = ")[1].split(" m")[0])
    # CircleTrajectory(): radius v/w = 2 m, centre q_r(0) + 2 (−sin, cos)(π/4).
    cx, cy = -2 * math.sin(math.pi / 4), 2 * math.cos(math.pi / 4)
    assert abs(math.hypot(x - cx, y - cy) - 2.0) < 0.05


@pytest.mark.parametrize("cls", controller_types())
def test_every_controller_entry_has_a_docs_entry(cls):
    with open(DOCS, encoding="utf-8") as handle:
        text = handle.read()
    assert f"### `!{cls.__name__}`" in text, f"!{cls.__name__} missing from docs"
    assert cls.__doc__ and cls.label and cls.color.startswith("#")


def _yaml_scenario_block():
    blocks, current = [], None
    with open(README, encoding="utf-8") as handle:
        for line in handle:
            if current is None and line.strip() == "```yaml":
                current = []
            elif current is not None and line.strip() == "```":
                blocks.append("".join(current))
                current = None
            elif current is not None:
                current.append(line)
    (block,) = [b for b in blocks if b.startswith("base: ") and "name: mine" in b]
    return block


@pytest.mark.parametrize("controller", ["TSMC", "BEL-TSMC"])
def test_readme_scenario_yaml_tracks_as_written(controller, tmp_path):
    # Copied as it is, on the plant it names (the contact plant), each of its
    # controllers tracks: status ok over the scenario's own run length.
    from drake_wmr.feasibility import check_reference
    from drake_wmr.scenario import load_scenario
    from drake_wmr.simulation import simulate

    path = tmp_path / "mine.yaml"
    path.write_text(_yaml_scenario_block(), encoding="utf-8")
    scenario = load_scenario(str(path))
    assert scenario.plant_name == "contact" and list(scenario.controllers) == [
        "TSMC",
        "BEL-TSMC",
    ]
    assert check_reference(scenario).feasible
    result = simulate(scenario, controller, raise_on_failure=False)
    assert result.status == "ok", result.reason
