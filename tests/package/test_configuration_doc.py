"""docs/configuration.md is the reference ``wbcomp config --markdown`` prints."""

from pathlib import Path

from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.runner.config_reference import ROOTS, field_rows, root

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
