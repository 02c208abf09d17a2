"""docs/configuration.md is the reference ``wbcomp config --markdown`` prints.

Every field of it has a source label (wbcomp/runner/config_sources.yaml).
"""

from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.runner import config_reference
from wbcomp.runner.config_reference import (
    ROOTS,
    field_rows,
    label_problem,
    labelled_rows,
    root,
    source_problems,
)

DOC = Path(__file__).resolve().parents[2] / "docs" / "configuration.md"


def test_configuration_doc_is_the_generated_reference():
    result = CliRunner().invoke(cli, ["config", "--markdown"])
    assert result.exit_code == 0, result.output
    assert DOC.read_text(encoding="utf-8") == result.output, (
        "docs/configuration.md is stale: run `wbcomp config --markdown > docs/configuration.md`"
    )


def test_every_root_has_rows_with_dotted_paths_and_units_from_docstrings():
    for target in ROOTS.values():
        rows = list(field_rows(root(target)))
        assert rows, target
        assert len({r.path for r in rows}) == len(rows), target
    task_rows = {r.path: r for r in field_rows(root(ROOTS["task file"]))}
    assert task_rows["sim.servo.bandwidth"].unit == "Hz"
    assert task_rows["sim.servo.bandwidth"].default == "20.0"
    assert "terrain.boxes[].height" in task_rows


def test_nested_defaults_are_those_of_the_default_instance():
    rows = {r.path: r for r in field_rows(root(ROOTS["controller.config of walking"]))}
    assert rows["ankle_compliance.z.k1"].default == "1500.0"
    assert rows["ankle_compliance.roll.k1"].default == "1000.0"
    assert rows["ankle_compliance.z.R"].default == "500.0"
    assert rows["ankle_compliance.z.k1"].unit == "N/m or N·m/rad"


def test_every_field_has_a_source_label_and_every_label_a_field():
    problems = source_problems()
    assert not problems, "label them in wbcomp/runner/config_sources.yaml:\n" + "\n".join(problems)


def test_the_sources_the_paper_and_the_bhr_code_base_give():
    walking = {r.path: r.source for r in labelled_rows("controller.config of walking")}
    assert walking["ankle_compliance.z.R"].startswith("paper: Table I")
    assert walking["walking.mass"].startswith("paper: Sec. V-A")
    for axis in ("roll", "pitch"):
        assert walking[f"ankle_compliance.{axis}.k1"].startswith("BHR code base")
        assert walking[f"ankle_compliance.{axis}.dp_limit"].startswith("BHR code base")
    assert walking["ankle_compliance.z.k1"].startswith("wbcomp's estimate")
    arm = {r.path: r.source for r in labelled_rows("controller.config of arm_compliance")}
    for name in ("stiffness", "damping", "rest_height"):
        assert arm[f"arm_compliance.impact.{name}"].startswith("BHR code base")
    task = {r.path: r.source for r in labelled_rows("task file")}
    assert task["terrain.boxes[].height"].startswith("paper: Sec. V-B")
    assert task["sensors.imu.delay"].startswith("wbcomp's choice")  # through "sensors.*.delay"


@dataclass(frozen=True)
class _Inner:
    gain: float = 1.0
    limit: float = 2.0


@dataclass(frozen=True)
class _Demo:
    period: float = 0.004
    inner: _Inner = field(default_factory=_Inner)


def test_a_new_field_without_a_label_or_a_stale_label_is_reported():
    labels = {"period": "wbcomp's choice", "inner.gain": "paper: Table I", "old": "wbcomp's choice"}
    problems = source_problems({"demo": _Demo}, {"demo": labels})
    assert problems == ["demo: inner.limit: no source label", "demo: old: labels no field"]
    labels = {"period": "wbcomp's choice", "*.gain": "paper: Table I", "*.limit": "guess"}
    problems = source_problems({"demo": _Demo}, {"demo": labels})
    assert problems == ["demo: inner.limit: " + label_problem("guess")]


@pytest.mark.parametrize(
    "label, valid",
    [
        ("paper: Table I", True),
        ("paper: Eq. (32)", True),
        ("paper", False),
        ("paper: somewhere", False),
        ("BHR code base", True),
        ("wbcomp's estimate (a quarter turn)", True),
        ("wbcomp's guess", False),
        ("robot description: BHR publications", True),
    ],
)
def test_label_kinds(label: str, valid: bool):
    assert (label_problem(label) == "") is valid


def test_a_field_labelled_twice_is_an_error():
    text = 'walking:\n  "mass": "paper: Sec. V-A"\n  "mass": "wbcomp\'s estimate"\n'
    with pytest.raises(ValueError, match="labelled twice: mass"):
        yaml.load(text, Loader=config_reference._UniqueKeys)
