"""``fsmrac info``: versions, caches, cores, extras and plug-ins, for a bug report."""

from __future__ import annotations

import json

import typer

from .common import JsonFlag, app


@app.command()
def info(json_: JsonFlag = False) -> None:
    """Versions, the compiled-code caches (and whether they are writable), cores, optional extras and
    plug-ins: what a bug report needs."""
    from ..info import report

    data = report()
    if json_:
        typer.echo(json.dumps(data, indent=2))
        return
    me, python = data["fsmrac"], data["python"]
    typer.echo(f"fsmrac {me['version']} ({me['package']}"
               + (")" if me["distribution"] else "; not installed as a distribution)"))
    typer.echo(f"python {python['version']} {python['implementation']} ({python['executable']})")
    typer.echo(f"platform {data['platform']}")
    typer.echo("dependencies: " + ", ".join(f"{name} {version or 'MISSING'}"
                                            for name, version in data["dependencies"].items()))
    for extra, entry in data["extras"].items():
        packages = ", ".join(f"{name} {version or 'missing'}" for name, version in entry["packages"].items())
        typer.echo(f"extra [{extra}]: {'present' if entry['present'] else 'not installed'} ({packages})")
    for cache in data["caches"]:
        state = "writable" if cache["writable"] else "NOT writable"
        if "modules" in cache:
            state += (f"; {cache['modules']} generated modules, {cache['megabytes']:g} MB, "
                      f"the {cache['kept']} most recently used kept")
        typer.echo(f"cache {cache['cache']}: {cache['path'] or '(none)'} ({state})")
    cores = data["cores"]
    typer.echo(f"cores: {cores['usable']} usable of {cores['machine']}; sweeps default to "
               f"{cores['sweep_workers_default']} workers")
    if not data["plugins"]:
        typer.echo("plug-ins: none")
    for plugin in data["plugins"]:
        what = f"failed: {plugin['error']}" if plugin["error"] else ", ".join(plugin["components"]) or "nothing"
        typer.echo(f"plug-in {plugin['name']} ({plugin['distribution']} {plugin['version']}): {what}")
    for name, value in data["environment"].items():
        typer.echo(f"env {name}={value}")
