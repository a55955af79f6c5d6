"""Commands about the components themselves: ``list`` and ``schema``."""

from __future__ import annotations

import json
from typing import Annotated, Optional

import typer

from ..registry import PACKAGE
from .common import JsonFlag, fail, app


@app.command("list")
def list_components(
    family: Annotated[Optional[str], typer.Argument(metavar="FAMILY", help="A component family: plant, actuator, command, disturbance, noise, controller, or one a registry adds (default: all).")] = None,
    json_: JsonFlag = False,
) -> None:
    """Every registered component with its keys, types, defaults, units and summary; components of
    plug-ins are marked with their distribution, and the plug-ins are listed last."""
    from ..api import components
    from ..errors import ConfigError

    try:
        listing = components(family)
    except ConfigError as exc:
        fail(str(exc))
    if json_:
        typer.echo(json.dumps(listing, indent=2, ensure_ascii=False))
        return
    for name, specs in listing.items():
        typer.echo(f"{name}:")
        for spec in specs:
            title = f"{spec['title']}: " if spec["title"] != spec["kind"] else ""
            origin = f"  [{spec['origin']}]" if spec["origin"] != PACKAGE else ""
            typer.echo(f"  {spec['kind']}{' (default)' if spec['default'] else ''} - {title}{spec['summary']}{origin}")
            rows = [[k["key"], k["type"], _default_text(k), k["units"], k["constraints"], k["description"]]
                    for k in spec["keys"]]
            if not rows:
                typer.echo("      (no keys)")
                continue
            widths = [max(len(r[i]) for r in rows) for i in range(5)]
            for row in rows:
                cells = [cell.ljust(width) for cell, width in zip(row, widths)] + [row[5]]
                typer.echo(("      " + "  ".join(cells)).rstrip())
    _plugin_lines()


def _plugin_lines() -> None:
    """The installed plug-ins: what each registered, or why it failed."""
    from ..plugins import GROUP, load

    loaded = load()
    if not loaded:
        return
    typer.echo(f"plug-ins (entry points {GROUP}):")
    for plugin in loaded:
        what = (f"failed: {plugin.error}" if plugin.error else
                ", ".join(f"{family.replace(' ', '_')} {kind}" for family, kind in sorted(plugin.components))
                or "registered nothing")
        typer.echo(f"  {plugin.name} ({plugin.value}) from {plugin.distribution} {plugin.version}: {what}")


def _default_text(key: dict) -> str:
    if key["required"]:
        return "(required)"
    value = key["default"]
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


@app.command()
def schema() -> None:
    """Print the JSON Schema of scenario files (for editors: fsmrac schema > fsmrac.schema.json)."""
    from ..api import scenario_schema

    typer.echo(json.dumps(scenario_schema(), indent=2, ensure_ascii=False))
