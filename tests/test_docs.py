"""The documentation: the MkDocs site builds with ``--strict`` (every link between pages checked), the
README's links point at files of the checkout, and every command example of README.md and docs/*.md
parses with the real CLI (options, types, sub-commands) and names files that exist.

A command example is a line of a ``sh`` block that starts with ``fsmrac`` (backslash continuations
joined, ``# comments`` and redirections dropped, a ``for VAR in ...; do`` loop expanded), or a ``$ fsmrac``
line of an output block. Parsing runs every option's type conversion and callback but not the command;
the scenario and sweep files an example names are then checked by ``fsmrac validate`` with its ``--set``
and ``--unset`` options (validation writes nothing): exit 0, or N where the line says ``# exit N`` (an
example of a refusal).
"""

from __future__ import annotations

import glob
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import typer

from fsmrac_cli.cli import app

from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: files the examples write before later examples of the same block read them
WRITTEN = ("results/",)


def shell_lines(text: str) -> list[str]:
    """The logical lines of the page's ``sh`` blocks, and the ``$ `` lines of its other blocks."""
    lines = []
    for language, block in re.findall(r"^```(\w*)\n(.*?)^```", text, flags=re.S | re.M):
        if language in ("sh", "bash", "shell"):
            lines += block.replace("\\\n", " ").splitlines()
        else:
            lines += [line[2:] for line in block.splitlines() if line.startswith("$ ")]
    return lines


def command_examples(text: str) -> list[list[str]]:
    """Each ``fsmrac`` command of the page as an argument list (without ``fsmrac``), ending in ``#exit=N``:
    the exit code its ``# exit N`` comment announces (0 without one)."""
    examples, loop = [], None
    for line in shell_lines(text):
        line = line.strip()
        match = re.fullmatch(r"for (\w+) in (.+?); do", line)
        if match:
            loop = (match.group(1), match.group(2).split())
            continue
        if line == "done":
            loop = None
            continue
        words = shlex.split(line, comments=True)
        if not words or words[0] != "fsmrac":
            continue
        for stop in (">", "2>", "2>&1", "|", "&&", ";"):
            if stop in words:
                words = words[:words.index(stop)]
        exit_code = re.search(r"#\s*exit (\d)", line)
        words.append(f"#exit={exit_code.group(1) if exit_code else 0}")
        values = loop[1] if loop and any(f"${loop[0]}" in w for w in words) else [None]
        for value in values:
            examples.append([w.replace(f"${loop[0]}", value) if value else w for w in words[1:]])
    return examples


def _without_running(command, reached: list):
    """``command`` (and every sub-command: typer's own click, so groups are told by ``commands``) with its
    callback replaced by one that only records the command's name and parameters."""
    command.callback = lambda *args, **kwargs: reached.append((command.name, kwargs))
    for sub in getattr(command, "commands", {}).values():
        _without_running(sub, reached)
    return command


def parse(argv: list[str]) -> list:
    """Parse ``fsmrac ARGV`` with the real CLI without running it; the (name, parameters) reached."""
    reached: list = []
    cli = _without_running(typer.main.get_command(app), reached)
    cli.main(argv, prog_name="fsmrac", standalone_mode=False)
    return reached


def _named_files(argv: list[str]) -> list[str]:
    return [a for a in argv if re.fullmatch(r"[\w./*-]+\.(yaml|h5)", a) and not a.startswith(WRITTEN)]


def _split(argv: list[str]) -> tuple[list[str], int]:
    """An example's arguments and the exit code its ``# exit N`` comment announces (default 0)."""
    return argv[:-1], int(argv[-1].removeprefix("#exit="))


EXAMPLES = [(page.name, _split(argv)[0]) for page in PAGES for argv in command_examples(page.read_text())]
EXIT_CODES = {tuple(_split(argv)[0]): _split(argv)[1] for page in PAGES for argv in command_examples(page.read_text())}


def test_the_pages_have_command_examples():
    pages = {name for name, _ in EXAMPLES}
    assert {"README.md", "commands.md"} <= pages
    assert len([1 for name, _ in EXAMPLES if name == "commands.md"]) >= 30
    commands = {argv[0] for _, argv in EXAMPLES}
    registered = {c.name for c in typer.main.get_command(app).commands.values()}
    assert registered <= commands, f"commands without an example: {sorted(registered - commands)}"


@pytest.mark.parametrize("page, argv", EXAMPLES, ids=[f"{name}: {' '.join(argv)[:60]}" for name, argv in EXAMPLES])
def test_command_example_parses_and_names_existing_files(page, argv, monkeypatch):
    monkeypatch.chdir(ROOT)
    reached = parse(argv)
    assert reached and reached[-1][0] == (argv[1] if argv[0] == "study" else argv[0])  # the command, not run
    for name in _named_files(argv):
        assert glob.glob(name), f"{page}: `fsmrac {' '.join(argv)}` names {name}, which is not in the checkout"


#: commands whose FILE arguments are scenario or sweep files that `fsmrac validate` checks
SCENARIO_COMMANDS = {"run", "validate", "design", "analyze", "margins", "rejection", "sweep", "batch"}


def validate_argv(argv: list[str]) -> list[str]:
    """``fsmrac validate`` of an example's scenario files with its ``--set`` / ``--unset`` options."""
    out = ["validate"]
    words = iter(argv[1:])
    for word in words:
        if word in ("--set", "--unset"):
            out += [word, next(words)]
        elif re.fullmatch(r"[\w./*-]+\.yaml", word):
            out += sorted(glob.glob(word))
    return out


VALIDATED = sorted({(tuple(validate_argv(argv)), EXIT_CODES[tuple(argv)]) for _, argv in EXAMPLES
                    if argv[0] in SCENARIO_COMMANDS and len(validate_argv(argv)) > 1})


@pytest.mark.parametrize("argv, code", VALIDATED, ids=[" ".join(a)[:70] for a, _ in VALIDATED])
def test_scenario_examples_validate(argv, code, monkeypatch):
    """Exit 0, or the code the example's ``# exit N`` comment announces (an example of a refusal)."""
    from typer.testing import CliRunner

    monkeypatch.chdir(ROOT)
    result = CliRunner().invoke(app, list(argv))
    assert result.exit_code == code, result.output


def test_a_wrong_example_would_fail():
    with pytest.raises(Exception, match="No such option: --no-such-option"):
        parse(["run", "configs/challenge.yaml", "--no-such-option"])
    with pytest.raises(Exception, match="Missing parameter: file"):
        parse(["sweep"])
    with pytest.raises(Exception, match="Input should be a valid integer"):
        parse(["sweep", "configs/challenge.yaml", "--workers", "many"])
    assert parse(["fourier", "--window", "20"])[-1] == ("fourier", {"window": 20.0, "out": Path("results/fourier"), "json_": False})
    assert command_examples("```sh\nfor f in a b; do\n  fsmrac run configs/$f.yaml --out x  # exit 1\ndone\n```\n"
                            "```\n$ fsmrac list actuator\nactuator:\n```\n") == [
        ["run", "configs/a.yaml", "--out", "x", "#exit=1"], ["run", "configs/b.yaml", "--out", "x", "#exit=1"],
        ["list", "actuator", "#exit=0"]]
    assert validate_argv(["sweep", "configs/challenge.yaml", "--grid", "sample_time=1e-4,1e-3", "--set", "a=1",
                          "--workers", "2"]) == ["validate", "configs/challenge.yaml", "--set", "a=1"]


def test_readme_links_point_into_the_checkout():
    text = (ROOT / "README.md").read_text()
    targets = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    assert targets
    missing = [t for t in targets if not t.startswith(("http://", "https://")) and not (ROOT / t).exists()]
    assert missing == []


def test_docs_site_builds_strict(tmp_path):
    pytest.importorskip("mkdocs")
    site = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file",
                           str(ROOT / "mkdocs.yml"), "--site-dir", str(site)],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "WARNING" not in done.stderr
    for page in sorted((ROOT / "docs").glob("*.md")):
        html = site / ("index.html" if page.stem == "index" else f"{page.stem}/index.html")
        assert html.exists(), page.name
    assert (site / "figures" / "challenge_disturbance.png").exists()
    # links to a heading (page.md#heading) land on an id of the built page
    ids = {html.parent: set(re.findall(r'id="([^"]+)"', html.read_text())) for html in site.rglob("index.html")}
    broken = []
    for html in site.rglob("index.html"):
        if html.parent not in ids or html.parent.name in ("search", "404"):
            continue
        for target, anchor in re.findall(r'href="([^"#:]*)#([^"]+)"', html.read_text()):
            folder = (html.parent / target).resolve() if target else html.parent
            if anchor not in ids.get(folder, set()):
                broken.append(f"{html.relative_to(site)}: {target}#{anchor}")
    assert broken == []
