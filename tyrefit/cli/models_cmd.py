"""``tyrefit models``: list the registered tyre models, or show one."""

from __future__ import annotations

import json
import math

import click

from tyrefit import models as registry
from tyrefit.cli.common import json_flag_option
from tyrefit.errors import InputError, did_you_mean


@click.group("models", invoke_without_command=True)
@json_flag_option
@click.pass_context
def models(ctx: click.Context, as_json: bool) -> None:
    """List the tyre models tyrefit knows (use 'models show NAME' for one)."""
    if ctx.invoked_subcommand is not None:
        return
    rows = []
    for name in registry.available():
        model = registry.get(name)
        rows.append({"name": name, "title": model.title, "parameters": len(model.spec),
                     "file_format": model.traits.file_format})
    if as_json:
        click.echo(json.dumps(rows, indent=2))
        return
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        click.echo(f"{r['name']:<{width}}  {r['title']}  "
                   f"({r['parameters']} parameters, .{r['file_format']} files)")


@models.command("show")
@click.argument("name")
@click.option("--group", help="Only the parameters of this group (e.g. fy0; the groups are "
              "listed when a wrong one is given).")
@json_flag_option
def show(name: str, group: str | None, as_json: bool) -> None:
    """Show a model: its parameters (unit, default, bounds, group), options, references."""
    model = registry.get(name)
    groups = sorted({p.group for p in model.spec.values() if p.group})
    if group is not None and group not in groups:
        raise InputError(f"model '{model.name}' has no parameter group '{group}'",
                         hint=did_you_mean(group, groups) or "groups: " + ", ".join(groups))
    params = [p for p in model.spec.values() if group is None or p.group == group]
    if as_json:
        click.echo(json.dumps({
            "name": model.name,
            "title": model.title,
            "variant": model.traits.variant,
            "references": list(model.references),
            "options": {o.name: {"default": o.default, "choices": list(o.choices),
                                 "doc": o.doc} for o in model.options.values()},
            "parameters": [{"name": p.name, "default": _num(p.default), "unit": p.unit,
                            "bounds": [_num(b) for b in p.bounds], "group": p.group,
                            "section": p.section, "doc": p.doc} for p in params],
        }, indent=2))
        return
    click.echo(f"{model.name}: {model.title}")
    if model.traits.variant:
        click.echo(f"variant: {model.traits.variant}")
    click.echo("axis system: ISO-W, SI units, radians")
    if model.options:
        click.echo("\noptions (evaluation switches):")
        for o in model.options.values():
            choices = f" {list(o.choices)}" if o.choices else ""
            click.echo(f"  {o.name} = {o.default!r}{choices}  {o.doc}")
    click.echo(f"\nparameters ({len(params)}):")
    click.echo(f"  {'name':<24} {'default':>12} {'unit':<8} {'bounds':<22} {'group':<14} doc")
    for p in params:
        default = "required" if p.default is None else f"{p.default:.6g}"
        lo, hi = p.bounds
        bounds = "" if (math.isinf(lo) and math.isinf(hi)) else f"[{lo:g}, {hi:g}]"
        click.echo(f"  {p.name:<24} {default:>12} {p.unit:<8} {bounds:<22} {p.group:<14} "
                   f"{p.doc}")
    if model.references:
        click.echo("\nreferences:")
        for ref in model.references:
            click.echo(f"  - {ref}")


def _num(x: float | None):
    if x is None:
        return None
    return None if math.isinf(x) else x
