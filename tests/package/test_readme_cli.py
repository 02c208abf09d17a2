"""The README's command table names every ``wbcomp`` command, and only those."""

import re
from pathlib import Path

from wbcomp.cli import COMMANDS

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_command_table_covers_every_command():
    text = README.read_text(encoding="utf-8")
    table = text[text.index("## Command line") :]
    table = table[: table.index("\n## ", 1)]
    named = set(re.findall(r"`wbcomp (\w+)", table))
    assert named == set(COMMANDS), (
        f"missing: {sorted(set(COMMANDS) - named)}, unknown: {sorted(named - set(COMMANDS))}"
    )
