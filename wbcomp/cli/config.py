"""``wbcomp config``: the reference table of every configuration field."""

from __future__ import annotations

import click


@click.command("config")
@click.option(
    "--markdown", is_flag=True, help="Print the Markdown reference (docs/configuration.md)."
)
def config(markdown: bool) -> None:
    """Every configuration field: path, type, default, unit and source.

    Without --markdown, one field per line (path, default, unit).
    """
    from ..runner.config_reference import ROOTS, field_rows, root
    from ..runner.config_reference import markdown as reference

    if markdown:
        click.echo(reference(), nl=False)
        return
    for section, target in ROOTS.items():
        click.echo(f"{section}:")
        for row in field_rows(root(target)):
            click.echo(f"  {row.path} = {row.default} {row.unit}".rstrip())
