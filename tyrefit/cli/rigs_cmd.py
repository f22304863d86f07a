"""``tyrefit rigs``: list the bundled rigs and test programmes, or show one."""

from __future__ import annotations

import json

import click

from tyrefit.cli.common import json_flag_option


@click.command("rigs")
@click.argument("name", required=False)
@json_flag_option
def rigs(name: str | None, as_json: bool) -> None:
    """List the bundled rigs and programmes (for 'tyrefit sweep --rig/--programme'), or
    print the file of the rig or programme NAME."""
    from tyrefit.rig.library import list_programmes, list_rigs

    rig_entries, programme_entries = list_rigs(), list_programmes()
    if name:
        _show(name, rig_entries, programme_entries)
        return
    if as_json:
        click.echo(json.dumps({
            "rigs": [{"name": e.name, "title": e.title, "path": str(e.path)}
                     for e in rig_entries],
            "programmes": [{"name": e.name, "title": e.title, "path": str(e.path)}
                           for e in programme_entries]}, indent=2))
        return
    for heading, entries in (("rigs", rig_entries), ("programmes", programme_entries)):
        click.echo(f"{heading}:")
        width = max((len(e.name) for e in entries), default=0)
        for e in entries:
            click.echo(f"  {e.name:<{width}}  {e.title}")
    click.echo("use: tyrefit sweep --rig NAME --programme NAME; 'tyrefit rigs NAME' prints "
               "a file")


def _show(name: str, rig_entries, programme_entries) -> None:
    from tyrefit.errors import ConfigError, did_you_mean

    for entry in (*rig_entries, *programme_entries):
        if entry.name == name:
            click.echo(f"# {entry.path}")
            click.echo(entry.path.read_text(encoding="utf-8").rstrip())
            return
    names = [e.name for e in (*rig_entries, *programme_entries)]
    raise ConfigError(f"no bundled rig or programme '{name}'",
                      hint=did_you_mean(name, names) or "names: " + ", ".join(names))
