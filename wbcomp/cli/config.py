"""``wbcomp config``: the reference table of every configuration field."""

from __future__ import annotations

import click


@click.command("config")
@click.option(
    "--markdown", is_flag=True, help="Print the Markdown reference (docs/configuration.md)."
)
def config(markdown: bool) -> None:
    """Every configuration field: path, type, default, unit and source.

    Without --markdown, one field per line (path, default, unit; source).
    """
    from ..runner.config_reference import ROOTS, labelled_rows
    from ..runner.config_reference import markdown as reference

    if markdown:
        click.echo(reference(), nl=False)
        return
    for section in ROOTS:
        click.echo(f"{section}:")
        for row in labelled_rows(section):
            click.echo(f"  {row.path} = {row.default} {row.unit}".rstrip() + f"; {row.source}")
