"""A generator of malformed scenario inputs, and the check every one of them must pass.

Every generated case is invalid by construction (a wrong type, a NaN, an
infinity, a value out of range or beyond what the machine can hold, a bad
encoding, a special file, a YAML bomb, an ``extends`` abuse, a bad ``--set``).
For each case and each command (``validate``, ``run``, ``design``) the CLI must:
exit with code 2, print no traceback, print one message that names the file and
the field, keep every message short, and write nothing.

``tests/test_fuzz.py`` runs the cases in-process (CliRunner) with a fixed seed.
Run this file to count failures in isolated child processes (a memory limit
and a timeout per case, so that hangs and runaway memory are counted too)::

    .venv/bin/python tests/fuzz_inputs.py [--seed 13] [--count 900]
"""

from __future__ import annotations

import copy
import os
import random
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import yaml

SEED = 13
#: libyaml's emitter where PyYAML has it: the same text as the pure-Python one for every case
#: (checked), in a quarter of the time; the cases are made at collection, in every pytest worker
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)

BASE = {
    "name": "fuzz",
    "duration": 0.2,
    "plant_step": 1.0e-4,
    "sample_time": 1.0e-4,
    "plant": {"kind": "delta_wing_roll"},
    "actuator": {"kind": "second_order", "omega": 50.0, "zeta": 0.7},
    "command": {"kind": "step_sequence", "amplitude_deg": 5.0, "period": 50.0},
    "disturbance": {"kind": "filtered_gust", "seed": 1},
    "noise": {"kind": "gaussian", "variance": 1.0e-4, "seed": 2},
    "reference": {"omega": 0.4, "zeta": 0.707},
    "controller": {"kind": "fsmrac", "leakage": "sigma"},
    "output": {"plots": False, "decimate": 10},
}

#: Sections whose kind a case may switch first: (section, section mapping).
VARIANTS = {
    "mfc": ("controller", {"kind": "mfc"}),
    "mrac": ("controller", {"kind": "mrac"}),
    "sine_disturbance": ("disturbance", {"kind": "sine", "amplitude": 0.2, "omega": 1.0}),
    "sine_command": ("command", {"kind": "sine", "amplitude_deg": 5.0, "frequency_hz": 0.02}),
    "constant_command": ("command", {"kind": "constant", "value_deg": 0.0}),
}

#: Numeric fields: dotted path -> (variant or None, kind of number, values invalid for this field only).
NUMERIC = {
    "duration": (None, "positive", [0, -1, 1e308, 1e7, 1e-6, 0.00015]),
    "plant_step": (None, "positive", [0, -1e-4, 1e-308, 1e-9, 1e308]),
    "sample_time": (None, "positive", [0, -1e-4, 1e308, 1e-5, 2.5e-4, 1.0]),
    "reference.omega": (None, "positive", [0, -0.4, 1e-308, 1e308]),
    "reference.zeta": (None, "positive", [0, -1, 1e308]),
    "actuator.omega": (None, "positive", [0, -50, 1e308, 5e4]),
    "actuator.zeta": (None, "positive", [0, -0.7, 1e308]),
    "controller.gamma": (None, "nonnegative", [-1]),
    "controller.sigma": (None, "nonnegative", [-2]),
    "controller.T": (None, "positive", [0, -200, 1e-308, 1e-3]),
    "controller.N": (None, "count", [0, -1, 10**6, 2**64, 2.5]),
    "controller.R": (None, "pair", [[0, 1], [1, 0], [-1, 1], [1], [1, 2, 3], [-1e308, 1]]),
    "mrac:controller.gamma": ("mrac", "nonnegative", [-1]),
    "mfc:controller.Qz": ("mfc", "six", [[".nan"] * 6, [1e308] * 6, [1, 1, 1], [-1, 1, 1, 1, 1, 1], [1, 1, 1, 1, 1, 0]]),
    "disturbance.seed": (None, "seed", [-1, 2**64, 2**63, 1.5]),
    "disturbance.corner": (None, "positive", [0, -1, 1000.0, 1e308]),
    "disturbance.peak_deg": (None, "nonnegative", [-15]),
    "disturbance.order": (None, "count", [0, 9, 2.5]),
    "disturbance.grid": (None, "positive", [0, -0.01, 1e-308, 1e-9, 1e308]),
    "disturbance.peak_window": (None, "positive", [0, -50, 1e308, 1e12]),
    "sine_disturbance:disturbance.amplitude": ("sine_disturbance", "real", []),
    "sine_disturbance:disturbance.omega": ("sine_disturbance", "positive", [0, -1, 1e308]),
    "sine_disturbance:disturbance.phase_deg": ("sine_disturbance", "real", []),
    "noise.variance": (None, "nonnegative", [-1]),
    "noise.seed": (None, "seed", [-1, 2**64]),
    "command.amplitude_deg": (None, "real", []),
    "command.period": (None, "positive", [0, -50]),
    "command.delay": (None, "real", []),
    "sine_command:command.frequency_hz": ("sine_command", "positive", [0, -0.02, 1e308]),
    "constant_command:command.value_deg": ("constant_command", "real", []),
    "plant.wing_rock": (None, "five", [[1, 2], [".nan", 0, 0, 0, 0], [".inf", 0, 0, 0, 0], "some"]),
    "plant.initial_roll_rate_deg": (None, "real", []),
    "plant.initial_roll_angle_deg": (None, "real", []),
    "output.decimate": (None, "count", [0, -1, 2**63, 2**64, 1e308, 2.5]),
    "simulation.max_roll_angle_deg": (None, "positive", [0, -1]),
    "expect.rms_error_deg.max": (None, "real", []),
}

#: Invalid for every numeric field (YAML text).
UNIVERSAL = [".nan", ".NaN", ".inf", "-.inf", "1.0e400", "true", "false", "'abc'", "'1.5'", "[1.0]", "{a: 1}", "~x",
             "'nan'", "'inf'"]


@dataclass
class Case:
    """One malformed input: files to create, the file the command gets, --set texts, what the message must name."""

    label: str
    cls: str
    files: dict = field(default_factory=dict)  # relative name -> bytes | ("fifo",) | ("symlink", target) | ("dir",)
    main: str = "bad.yaml"
    sets: list = field(default_factory=list)
    field: str = ""  # a text the message must contain (the field), "" for file-level problems
    commands: tuple = ("validate", "run", "design")
    subprocess: bool = False  # run in a child process with a timeout (special files)
    argv: Optional[list] = None  # a whole command line instead (sweep, fourier, ...); {dir} is the case directory


def _dump(data) -> bytes:
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False).encode()


def _set_path(data: dict, dotted: str, raw_yaml: str) -> dict:
    data = copy.deepcopy(data)
    node = data
    parts = dotted.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = _PLACEHOLDER
    text = yaml.dump(data, Dumper=_DUMPER, sort_keys=False)
    return text.replace(_PLACEHOLDER, raw_yaml)


_PLACEHOLDER = "__FUZZ_VALUE__"


def _yaml_value(value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, list):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    return repr(value) if isinstance(value, float) else str(value)


def _base_for(variant: Optional[str]) -> dict:
    data = copy.deepcopy(BASE)
    if variant:
        section, body = VARIANTS[variant]
        data[section] = copy.deepcopy(body)
    return data


def numeric_cases() -> list[Case]:
    out = []
    for key, (variant, kind, specific) in NUMERIC.items():
        dotted = key.split(":")[-1]
        values = list(specific)
        if kind in ("pair", "six", "five"):
            width = {"pair": 2, "six": 6, "five": 5}[kind]
            values += [[u] + ["1.0"] * (width - 1) for u in (".nan", ".inf", "true", "'abc'")]
        else:
            values += UNIVERSAL
        base = _base_for(variant)
        for value in values:
            text = _set_path(base, dotted, _yaml_value(value))
            field_name = dotted if not dotted.startswith("expect") else "expect.rms_error_deg"
            out.append(Case(f"{key}={_yaml_value(value)}", "value", {"bad.yaml": text.encode()}, field=field_name))
            # the same value through --set on a valid file
            out.append(Case(f"--set {dotted}={_yaml_value(value)}", "set", {"bad.yaml": _dump(base)},
                            sets=[f"{dotted}={_yaml_value(value)}"], field=field_name))
    return out


def _nested(depth: int) -> str:
    return "[" * depth + "1" + "]" * depth


def structure_cases() -> list[Case]:
    base = _dump(BASE).decode()
    cases = [
        Case("top-level list", "structure", {"bad.yaml": b"- 1\n- 2\n"}),
        Case("top-level scalar", "structure", {"bad.yaml": b"42\n"}),
        Case("section is a list", "structure", {"bad.yaml": (base + "reference: [1, 2]\n").encode()}, field="reference"),
        Case("controller is text", "structure", {"bad.yaml": base.replace("controller:", "old:").encode()
                                                  + b"controller: fsmrac\n"}, field="controller"),
        Case("kind is a list", "structure", {"bad.yaml": base.replace("kind: fsmrac", "kind: [fsmrac]").encode()},
             field="controller.kind"),
        Case("kind unknown", "structure", {"bad.yaml": base.replace("kind: fsmrac", "kind: fsmarc").encode()},
             field="controller.kind"),
        Case("unknown key", "structure", {"bad.yaml": (base + "durtion: 3\n").encode()}, field="durtion"),
        Case("100000-character kind", "structure",
             {"bad.yaml": base.replace("kind: fsmrac", "kind: " + "k" * 100000).encode()}, field="controller.kind"),
        Case("1000-character unknown key", "structure",
             {"bad.yaml": (base.replace("reference:", "old_reference:") + "reference: {'" + "k" * 1000 + "': 1}\n").encode()},
             field="reference.kkkk"),
        Case("duplicate top-level key", "duplicate", {"bad.yaml": (base + "duration: 0.3\n").encode()},
             field="duration"),
        Case("duplicate nested key", "duplicate",
             {"bad.yaml": base.replace("  zeta: 0.7\n", "  zeta: 0.7\n  zeta: 0.8\n", 1).encode()}, field="zeta"),
        Case("duplicate key in flow mapping", "duplicate",
             {"bad.yaml": (base.replace("noise:", "old_noise:") + "noise: {kind: none, kind: none}\n").encode()},
             field="kind"),
        Case("python tag", "tag", {"bad.yaml": (base + "description: !!python/object/apply:os.system ['true']\n").encode()}),
        Case("unknown tag", "tag", {"bad.yaml": (base + "description: !custom x\n").encode()}),
        Case("binary tag", "tag", {"bad.yaml": (base + "name: !!binary aGVsbG8=\n").encode()}, field="name"),
        Case("timestamp as number", "value", {"bad.yaml": base.replace("duration: 0.2", "duration: 2001-12-14").encode()},
             field="duration"),
        Case("1000-deep nesting", "depth", {"bad.yaml": (base + f"description: {_nested(1000)}\n").encode()}),
        Case("100-deep nesting", "depth", {"bad.yaml": (base + f"description: {_nested(100)}\n").encode()}),
        Case("deep block mappings", "depth",
             {"bad.yaml": (base + "x:\n" + "".join("  " * (i + 1) + f"k{i}:\n" for i in range(300))
                           + "  " * 301 + "v: 1\n").encode()}),
        Case("billion laughs", "alias", {"bad.yaml": (base + _laughs(9)).encode()}),
        Case("billion laughs in a numeric field", "alias", {"bad.yaml": (base.replace("duration: 0.2\n", "")
                                                                         + _laughs(9, key="duration")).encode()}),
        Case("alias bomb via merge key", "alias", {"bad.yaml": (base + _merge_bomb(12)).encode()}),
        Case("240-character name", "value", {"bad.yaml": base.replace("name: fuzz", "name: " + "n" * 240).encode()},
             field="name"),
        Case("empty name", "value", {"bad.yaml": base.replace("name: fuzz", "name: ''").encode()}, field="name"),
        Case("name with a slash", "value", {"bad.yaml": base.replace("name: fuzz", "name: a/b").encode()}, field="name"),
        Case("NUL in output.dir", "value", {"bad.yaml": (base.replace("output:", "output:\n  dir: \"a\\0b\"", 1)).encode()},
             field="output.dir"),
        Case("5000-character output.dir", "value",
             {"bad.yaml": (base.replace("output:", "output:\n  dir: " + "d" * 5000, 1)).encode()}, field="output.dir"),
        Case("300-character output.dir component", "value",
             {"bad.yaml": (base.replace("output:", "output:\n  dir: x/" + "d" * 300, 1)).encode()}, field="output.dir"),
        Case("long bad value is cut", "value",
             {"bad.yaml": (base.replace("duration: 0.2", "duration: '" + "x" * 100000 + "'")).encode()},
             field="duration"),
        Case("duration below plant_step", "value", {"bad.yaml": base.replace("duration: 0.2", "duration: 5.0e-05").encode()},
             field="duration"),
        Case("R not positive definite via --set", "set", {"bad.yaml": base.encode()}, sets=["controller.R=[0, 1]"],
             field="controller.R"),
        Case("corner above the gust Nyquist frequency", "value",
             {"bad.yaml": base.replace("seed: 1", "seed: 1\n  grid: 0.01\n  corner: 400.0").encode()},
             field="disturbance.corner"),
        Case("harmonics above the controller Nyquist", "value",
             {"bad.yaml": base.replace("leakage: sigma", "leakage: sigma\n  N: 10\n  T: 0.001").encode()},
             field="controller.T"),
        Case("huge run asks for too much memory", "resource",
             {"bad.yaml": base.replace("duration: 0.2", "duration: 3000.0").replace("decimate: 10", "decimate: 1").encode()},
             field="duration"),
        Case("tiny plant step asks for too much memory", "resource",
             {"bad.yaml": base.replace("plant_step: 0.0001", "plant_step: 1.0e-09").replace(
                 "sample_time: 0.0001", "sample_time: 1.0e-09").replace("decimate: 10", "decimate: 1").encode()},
             field="plant_step"),
        Case("gust grid asks for too much memory", "resource",
             {"bad.yaml": base.replace("seed: 1", "seed: 1\n  grid: 1.0e-8\n  corner: 1.0").encode()},
             field="disturbance.grid"),
        Case("peak window asks for too much memory", "resource",
             {"bad.yaml": base.replace("seed: 1", "seed: 1\n  peak_window: 1.0e9").encode()},
             field="disturbance.peak_window"),
    ]
    return cases


def _laughs(levels: int, key: str = "description") -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        refs = ", ".join(f"*a{i - 1}" for _ in range(9))
        lines.append(f"a{i}: &a{i} [{refs}]")
    lines.append(f"{key}: *a{levels - 1}")
    return "\n".join(lines) + "\n"


def _merge_bomb(levels: int) -> str:
    lines = ["m0: &m0 {k0: 1, k1: 2}"]
    for i in range(1, levels):
        lines.append(f"m{i}: &m{i} {{x: [*m{i - 1}, *m{i - 1}, *m{i - 1}, *m{i - 1}]}}")
    lines.append(f"controller: {{<<: *m{levels - 1}, kind: fsmrac}}")
    return "\n".join(lines) + "\n"


def encoding_cases() -> list[Case]:
    base = _dump(BASE).decode()
    latin = base.replace("name: fuzz", "name: fuzz\ndescription: caf\xe9").encode("latin-1")
    return [
        Case("Latin-1 byte", "encoding", {"bad.yaml": latin}),
        Case("Latin-1 byte in a comment", "encoding", {"bad.yaml": b"# r\xe9sum\xe9\n" + base.encode()}),
        Case("UTF-16 with BOM", "encoding", {"bad.yaml": base.encode("utf-16")}),
        Case("UTF-16 LE without BOM", "encoding", {"bad.yaml": base.encode("utf-16-le")}),
        Case("UTF-32", "encoding", {"bad.yaml": base.encode("utf-32")}),
        Case("NUL byte", "encoding", {"bad.yaml": base.encode() + b"\x00\n"}),
        Case("truncated UTF-8 sequence", "encoding", {"bad.yaml": base.encode() + b"description: \xe2\x82\n"}),
        Case("non-UTF-8 extends parent", "encoding",
             {"parent.yaml": latin, "bad.yaml": b"extends: parent.yaml\nname: child\n"}, field="parent.yaml"),
        Case("control character", "encoding", {"bad.yaml": base.encode() + b"description: a\x07b\n"}),
    ]


def file_cases() -> list[Case]:
    base = _dump(BASE)
    return [
        Case("a directory", "file", {"bad.yaml": ("dir",)}),
        Case("a symlink loop", "file", {"bad.yaml": ("symlink", "loop.yaml"), "loop.yaml": ("symlink", "bad.yaml")}),
        Case("a dangling symlink", "file", {"bad.yaml": ("symlink", "nowhere.yaml")}),
        Case("a FIFO", "file", {"bad.yaml": ("fifo",)}, subprocess=True),
        Case("/dev/zero", "file", {"bad.yaml": ("symlink", "/dev/zero")}, subprocess=True),
        Case("/dev/zero as extends target", "file", {"bad.yaml": b"extends: /dev/zero\nname: x\n"}, field="/dev/zero",
             subprocess=True),
        Case("a FIFO as extends target", "file", {"pipe.yaml": ("fifo",), "bad.yaml": b"extends: pipe.yaml\nname: x\n"},
             field="pipe.yaml", subprocess=True),
        Case("a 3 MB file", "file", {"bad.yaml": base + b"# " + b"x" * (3 << 20) + b"\n"}),
        Case("a 3 MB value", "file", {"bad.yaml": base + b"description: " + b"x" * (3 << 20) + b"\n"}),
        Case("empty file", "structure", {"bad.yaml": b""}, field="controller"),
        Case("extends is a number", "extends", {"bad.yaml": base + b"extends: 5\n"}, field="extends"),
        Case("extends is a list", "extends", {"bad.yaml": base + b"extends: [a.yaml]\n"}, field="extends"),
        Case("extends a missing file", "extends", {"bad.yaml": base + b"extends: missing.yaml\n"}, field="missing.yaml"),
        Case("extends a directory", "extends", {"sub/x": b"", "bad.yaml": base + b"extends: sub\n"}, field="sub"),
        Case("extends itself", "extends", {"bad.yaml": base + b"extends: bad.yaml\n"}, field="extends"),
        Case("extends NUL", "extends", {"bad.yaml": base + b"extends: \"a\\0b\"\n"}, field="extends"),
        Case("extends a 5000-character name", "extends", {"bad.yaml": base + b"extends: " + b"e" * 5000 + b"\n"},
             field="extends"),
        Case("1500-deep extends chain", "extends", _chain(1500), field="extends"),
        Case("40-deep extends chain", "extends", _chain(40), field="extends"),
        Case("extends a broken parent", "extends",
             {"parent.yaml": b"name: p\ncontroller: {kind: fsmrac\n", "bad.yaml": b"extends: parent.yaml\n"},
             field="parent.yaml"),
        Case("extends a list file", "extends", {"parent.yaml": b"- 1\n", "bad.yaml": b"extends: parent.yaml\n"},
             field="parent.yaml"),
        Case("missing file", "file", {}, main="missing.yaml"),
    ]


def _chain(depth: int) -> dict:
    files = {f"c{i}.yaml": f"extends: c{i + 1}.yaml\n".encode() for i in range(depth)}
    files[f"c{depth}.yaml"] = _dump(BASE)
    files["bad.yaml"] = b"extends: c0.yaml\nname: chain\n"
    return files


def set_cases() -> list[Case]:
    base = _dump(BASE)
    texts = {
        "=1": "", "nokey": "", ".=1": "", "a..b=1": "", "controller..gamma=1": "controller",
        "duration.x=1": "duration", "controller=[1]": "controller", "controller=fsmrac": "controller",
        "name=''": "name", "controller.gamma={a: [": "controller.gamma", "reference=5": "reference",
        "controller.kind=nope": "controller.kind", "output.dir=\0": "output.dir",
        "duration=" + _nested(1000): "duration", "controller.gamma=" + "9" * 5000: "controller.gamma",
        "description=" + "[" * 200: "description", "controller.gamma=!!python/name:os.system": "controller.gamma",
        "duration={a: 1, a: 2}": "duration",
    }
    return [Case(f"--set {text[:40]!r}", "set", {"bad.yaml": base}, sets=[text], field=name) for text, name in texts.items()]


def command_cases() -> list[Case]:
    """Sweep and other commands' bad arguments (each must exit 2 and write nothing)."""
    base = _dump(BASE)
    sweep = {"bad.yaml": base}
    out = [
        Case("sweep --seeds abc", "sweep", dict(sweep), field="--seeds",
             argv=["sweep", "{dir}/bad.yaml", "--seeds", "abc", "--out", "{dir}/out"]),
        Case("sweep --seeds 0:1000000000", "sweep", dict(sweep), field="--seeds",
             argv=["sweep", "{dir}/bad.yaml", "--seeds", "0:1000000000", "--out", "{dir}/out"]),
        Case("sweep --seeds -3", "sweep", dict(sweep), field="--seeds",
             argv=["sweep", "{dir}/bad.yaml", "--seeds", "-3", "--out", "{dir}/out"]),
        Case("sweep --seeds [1, true]", "sweep", dict(sweep), field="--seeds",
             argv=["sweep", "{dir}/bad.yaml", "--seeds", "[1, true]", "--out", "{dir}/out"]),
        Case("sweep --grid range(1,1e9,1)", "sweep", dict(sweep), field="--grid actuator.omega",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "actuator.omega=range(1,1e9,1)", "--out", "{dir}/out"]),
        Case("sweep --grid logspace(0,1,1e9)", "sweep", dict(sweep), field="--grid actuator.omega",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "actuator.omega=logspace(0,1,1e9)", "--out", "{dir}/out"]),
        Case("sweep --grid range(1,2,0)", "sweep", dict(sweep), field="--grid actuator.omega",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "actuator.omega=range(1,2,0)", "--out", "{dir}/out"]),
        Case("sweep --grid linspace(0,nan,3)", "sweep", dict(sweep), field="--grid actuator.omega",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "actuator.omega=linspace(0,nan,3)", "--out", "{dir}/out"]),
        Case("sweep --grid duration=.inf", "sweep", dict(sweep), field="duration",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "duration=.inf", "--out", "{dir}/out"]),
        Case("sweep --grid duration=.nan", "sweep", dict(sweep), field="duration",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "duration=.nan", "--out", "{dir}/out"]),
        Case("sweep empty --grid value", "sweep", dict(sweep), field="--grid duration",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "duration=", "--out", "{dir}/out"]),
        Case("sweep empty --grid value (commas)", "sweep", dict(sweep), field="--grid duration",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "duration=,,", "--out", "{dir}/out"]),
        Case("sweep 10^8-point grid", "sweep", dict(sweep), field="runs",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "actuator.omega=linspace(40,60,10000)",
                   "--grid", "actuator.zeta=linspace(0.5,0.9,10000)", "--out", "{dir}/out"]),
        Case("sweep unknown grid key", "sweep", dict(sweep), field="controller.gama",
             argv=["sweep", "{dir}/bad.yaml", "--grid", "controller.gama=1,2", "--out", "{dir}/out"]),
        Case("sweep file with seeds: true", "sweep",
             {"base.yaml": base, "bad.yaml": b"base: base.yaml\ngrid: {duration: [0.2]}\nseeds: true\n"},
             field="seeds", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with grid a list", "sweep",
             {"base.yaml": base, "bad.yaml": b"base: base.yaml\ngrid: [1, 2]\n"},
             field="grid", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with a bad base", "sweep",
             {"base.yaml": b"name: b\ncontroller: {kind: nope}\n", "bad.yaml": b"base: base.yaml\ngrid: {duration: [0.2]}\n"},
             field="controller.kind", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with a 240-character name", "sweep",
             {"base.yaml": base, "bad.yaml": b"base: base.yaml\nname: " + b"s" * 240 + b"\ngrid: {duration: [0.2]}\n"},
             field="name", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("validate a bad sweep file", "sweep",
             {"base.yaml": base, "bad.yaml": b"base: base.yaml\ngrid: {duration: [.nan]}\n"},
             field="duration", argv=["validate", "{dir}/bad.yaml"]),
        Case("sweep unreachable scheduler", "sweep", dict(sweep), field="--scheduler",
             argv=["sweep", "{dir}/bad.yaml", "--scheduler", "tcp://127.0.0.1:9", "--out", "{dir}/out"]),
        Case("fourier --window inf", "other", {}, field="--window", main="",
             argv=["fourier", "--window", "inf", "--out", "{dir}/out"]),
        Case("fourier --window nan", "other", {}, field="--window", main="",
             argv=["fourier", "--window", "nan", "--out", "{dir}/out"]),
        Case("fourier --window 1e308", "other", {}, field="--window", main="",
             argv=["fourier", "--window", "1e308", "--out", "{dir}/out"]),
        Case("analyze --run missing", "other", {"bad.yaml": base}, field="missing.h5", main="missing.h5",
             argv=["analyze", "{dir}/bad.yaml", "--run", "{dir}/missing.h5", "--out", "{dir}/out"]),
        Case("analyze --run not HDF5", "other", {"bad.yaml": base, "run.h5": b"not hdf5"}, field="run.h5", main="run.h5",
             argv=["analyze", "{dir}/bad.yaml", "--run", "{dir}/run.h5", "--out", "{dir}/out"]),
        Case("analyze --run not HDF5 --at", "other", {"run.h5": b"not hdf5"}, field="--run", main="run.h5",
             argv=["analyze", "--run", "{dir}/run.h5", "--at", "1"]),
        Case("analyze --run a scenario --at", "other", {"bad.yaml": base}, field="--run", main="bad.yaml",
             argv=["analyze", "--run", "{dir}/bad.yaml", "--at", "1"]),
        Case("analyze --at without --run", "other", {}, field="--at", main="", argv=["analyze", "--at", "1"]),
        Case("analyze --at not a time", "other", {"run.h5": b"not hdf5"}, field="--at", main="",
             argv=["analyze", "--run", "{dir}/run.h5", "--at", "soon"]),
    ]
    for case in out:
        case.commands = ()
    return out


def more_command_cases() -> list[Case]:
    """Bad arguments and files of margins, study, compare, list, schema and sweep files (issue 20)."""
    base = _dump(BASE)
    sweep_file = b"base: base.yaml\ngrid: {duration: [0.2]}\n"
    out = [
        Case("margins --only unknown", "margins", {"bad.yaml": base}, field="--only 'nope'", main="",
             argv=["margins", "{dir}/bad.yaml", "--only", "nope", "--workers", "1"]),
        Case("margins --rms-factor nan", "margins", {"bad.yaml": base}, field="--rms-factor", main="",
             argv=["margins", "{dir}/bad.yaml", "--rms-factor", "nan", "--workers", "1"]),
        Case("margins --rms-factor inf", "margins", {"bad.yaml": base}, field="--rms-factor", main="",
             argv=["margins", "{dir}/bad.yaml", "--rms-factor", "inf", "--workers", "1"]),
        Case("margins --rms-factor 0.5", "margins", {"bad.yaml": base}, field="--rms-factor", main="",
             argv=["margins", "{dir}/bad.yaml", "--rms-factor", "0.5", "--workers", "1"]),
        Case("margins --workers 0", "margins", {"bad.yaml": base}, field="--workers", main="",
             argv=["margins", "{dir}/bad.yaml", "--workers", "0"]),
        Case("margins a bad value", "margins", {"bad.yaml": base}, field="duration",
             argv=["margins", "{dir}/bad.yaml", "--set", "duration=.nan", "--workers", "1"]),
        Case("margins --markdown below a file", "margins", {"bad.yaml": base, "f": b"x"}, field="--markdown",
             main="f", argv=["margins", "{dir}/bad.yaml", "--markdown", "{dir}/f/x.md", "--workers", "1"]),
        Case("margins sweep file with a NaN axis", "margins", {"base.yaml": base, "bad.yaml": b"base: base.yaml\n"
                                                               b"grid: {duration: [.nan]}\n"}, field="duration",
             argv=["margins", "{dir}/bad.yaml", "--workers", "1"]),
        Case("margins sweep file --only unknown", "margins", {"base.yaml": base, "bad.yaml": sweep_file},
             field="--only 'nope'", main="", argv=["margins", "{dir}/bad.yaml", "--only", "nope", "--out",
                                                   "{dir}/out", "--workers", "1"]),
        Case("margins sweep --out below a file", "margins", {"base.yaml": base, "f": b"x", "bad.yaml": sweep_file},
             field="f/out", main="", argv=["margins", "{dir}/bad.yaml", "--out", "{dir}/f/out", "--workers", "1"]),
        Case("study laws --out below a file", "study", {"f": b"x"}, field="f/out", main="",
             argv=["study", "laws", "--quick", "--out", "{dir}/f/out", "--workers", "1"]),
        Case("study laws --workers 0", "study", {}, field="--workers", main="",
             argv=["study", "laws", "--quick", "--out", "{dir}/out", "--workers", "0"]),
        Case("study unknown", "study", {}, field="nope", main="", argv=["study", "nope"]),
        Case("compare a missing file", "compare", {}, field="missing.h5", main="missing.h5",
             argv=["compare", "{dir}/missing.h5", "--out", "{dir}/out/c.png"]),
        Case("compare a text file", "compare", {"run.h5": b"nope"}, field="run.h5", main="run.h5",
             argv=["compare", "{dir}/run.h5", "--out", "{dir}/out/c.png"]),
        Case("compare a truncated HDF5 file", "compare", {"run.h5": b"\x89HDF\r\n\x1a\n" + b"\0" * 100},
             field="run.h5", main="run.h5", argv=["compare", "{dir}/run.h5", "--out", "{dir}/out/c.png"]),
        Case("compare a directory", "compare", {"run.h5": ("dir",)}, field="run.h5", main="run.h5",
             argv=["compare", "{dir}/run.h5", "--out", "{dir}/out/c.png"]),
        Case("compare no file", "compare", {}, field="FILE", main="", argv=["compare", "--out", "{dir}/out/c.png"]),
        Case("list an unknown family", "list", {}, field="nope", main="", argv=["list", "nope"]),
        Case("list a 5000-character family", "list", {}, field="fsmrac list", main="", argv=["list", "x" * 5000]),
        Case("list two families", "list", {}, field="fsmrac list", main="", argv=["list", "plant", "noise"]),
        Case("list --json=3", "list", {}, field="--json", main="", argv=["list", "--json=3"]),
        Case("schema with an argument", "schema", {}, field="fsmrac schema", main="", argv=["schema", "extra"]),
        Case("schema with an option", "schema", {}, field="--out", main="", argv=["schema", "--out", "{dir}/x"]),
        Case("sweep file whose base is missing", "sweep", {"bad.yaml": b"base: none.yaml\ngrid: {duration: [0.2]}\n"},
             field="none.yaml", main="none.yaml", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file whose base is a directory", "sweep", {"d/x": b"", "bad.yaml": b"base: d\n"
                                                              b"grid: {duration: [0.2]}\n"},
             field="d", main="d", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file whose base is itself", "sweep", {"bad.yaml": b"base: bad.yaml\ngrid: {duration: [0.2]}\n"},
             field="grid", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with an empty axis", "sweep", {"base.yaml": base, "bad.yaml": b"base: base.yaml\n"
                                                        b"grid: {duration: []}\n"},
             field="grid.duration", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with seeds 5:2", "sweep", {"base.yaml": base, "bad.yaml": sweep_file + b"seeds: '5:2'\n"},
             field="seeds", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with max_runs -1", "sweep", {"base.yaml": base, "bad.yaml": sweep_file + b"max_runs: -1\n"},
             field="max_runs", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with max_runs true", "sweep", {"base.yaml": base, "bad.yaml": sweep_file + b"max_runs: true\n"},
             field="max_runs", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with an unknown key", "sweep", {"base.yaml": base, "bad.yaml": sweep_file + b"gird: 1\n"},
             field="gird", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with a NaN in set", "sweep", {"base.yaml": base, "bad.yaml": sweep_file
                                                       + b"set: {controller.gamma: .nan}\n"},
             field="controller.gamma", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with set a list", "sweep", {"base.yaml": base, "bad.yaml": sweep_file + b"set: [1]\n"},
             field="set", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with a NUL in out", "sweep", {"base.yaml": base, "bad.yaml": sweep_file
                                                       + b"out: \"a\\0b\"\n"},
             field="out", argv=["sweep", "{dir}/bad.yaml"]),
        Case("sweep --out below a file", "sweep", {"base.yaml": base, "f": b"x", "bad.yaml": sweep_file},
             field="f/out", main="", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/f/out"]),
        Case("sweep file with a controller axis entry 5", "sweep", {"base.yaml": base, "bad.yaml": b"base: base.yaml\n"
                                                                    b"grid: {controller: [{kind: fsmrac}, 5]}\n"},
             field="controller", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep file with a delay longer than the run", "sweep",
             {"base.yaml": base, "bad.yaml": b"base: base.yaml\ngrid: {delay.measurement: [0.0, 3.7e19]}\n"},
             field="delay.measurement", argv=["sweep", "{dir}/bad.yaml", "--out", "{dir}/out"]),
        Case("sweep --unset with a value", "sweep", {"base.yaml": base, "bad.yaml": sweep_file}, field="--unset",
             main="", argv=["sweep", "{dir}/bad.yaml", "--unset", "a=b", "--out", "{dir}/out"]),
        Case("a delay longer than the run", "value", {"bad.yaml": base}, sets=["delay.measurement=3.7e19"],
             field="delay.measurement"),
        Case("limits.seconds 0", "value", {"bad.yaml": base}, sets=["limits.seconds=0"], field="limits.seconds"),
    ]
    for case in out:
        if case.argv is not None:
            case.commands = ()
    return out


def all_cases(seed: int = SEED, count: Optional[int] = None) -> list[Case]:
    """Every case (a fixed, deterministic list), or a seeded sample of ``count`` of them
    that always keeps the structural, file, encoding and command cases."""
    fixed = structure_cases() + encoding_cases() + file_cases() + set_cases() + command_cases() + more_command_cases()
    values = numeric_cases()
    if count is not None and count < len(fixed) + len(values):
        values = random.Random(seed).sample(values, max(0, count - len(fixed)))
    return fixed + values


# ---------------------------------------------------------------------------
# materialising a case and checking one command
# ---------------------------------------------------------------------------
def materialise(case: Case, directory: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    for name, content in case.files.items():
        path = directory / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, tuple):
            if content[0] == "fifo":
                os.mkfifo(path)
            elif content[0] == "symlink":
                os.symlink(content[1], path)
            elif content[0] == "dir":
                path.mkdir()
        else:
            path.write_bytes(content)


def snapshot(directory: Path) -> set:
    out = set()
    for root, dirs, files in os.walk(directory, followlinks=False):
        for name in dirs + files:
            out.add(os.path.relpath(os.path.join(root, name), directory))
    return out


def argv_for(case: Case, command: str, directory: Path) -> list[str]:
    if case.argv is not None:
        return [a.replace("{dir}", str(directory)) for a in case.argv]
    args = [command, str(directory / case.main)]
    for text in case.sets:
        args += ["--set", text]
    if command == "run":
        args += ["--out", str(directory / "out"), "--no-plots", "--no-progress"]
    return args


def problems_of(case: Case, command: str, code: int, stdout: str, stderr: str, before: set, after: set,
                directory: Path) -> list[str]:
    """What is wrong with one command's outcome ([] if nothing)."""
    out = []
    text = stdout + stderr
    if "Traceback" in text:
        out.append("traceback")
    if code != 2:
        out.append(f"exit code {code}")
    if code == 2:
        if not any(line.startswith("error: ") for line in stderr.splitlines()):
            out.append("no 'error:' message")
        named = case.main
        if case.main and named and not case.field.startswith("--") and named not in stderr:
            out.append("message does not name the file")
        if case.field and case.field not in stderr:
            out.append(f"message does not name {case.field!r}")
        if "Fix" not in stderr:
            out.append("message gives no fix")
        longest = max((len(line) for line in stderr.splitlines()), default=0)
        if longest > 2000 or len(stderr) > 20000:
            out.append(f"message too long ({len(stderr)} characters)")
    written = sorted(after - before)
    if written:
        out.append(f"wrote {written[:3]}")
    return out


def is_fifo(path: Path) -> bool:
    try:
        return stat.S_ISFIFO(os.lstat(path).st_mode)
    except OSError:
        return False


# ---------------------------------------------------------------------------
# counting in isolated children (before/after numbers for the issue)
# ---------------------------------------------------------------------------
def _child(case: Case, command: str, directory: Path, queue_fd: int, memory_bytes: int) -> None:
    import io
    import json
    import resource
    import signal

    resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    signal.alarm(25)
    from typer.testing import CliRunner

    from fsmrac_cli.cli import app

    before = snapshot(directory)
    try:
        result = CliRunner().invoke(app, argv_for(case, command, directory))
        code, out_text, err_text = result.exit_code, result.stdout, result.stderr
        if result.exception is not None and not isinstance(result.exception, SystemExit):
            import traceback

            err_text += "Traceback\n" + "".join(traceback.format_exception(result.exception))[-400:]
            if isinstance(result.exception, MemoryError):
                err_text += "\nMEMORY"
    except MemoryError:
        code, out_text, err_text = -1, "", "Traceback MEMORY"
    after = snapshot(directory)
    found = problems_of(case, command, code, out_text, err_text, before, after, directory)
    os.write(queue_fd, json.dumps({"problems": found, "memory": "MEMORY" in err_text}).encode())
    os._exit(0)


def count(cases: list[Case], work: Path, memory_gb: float = 3.0, timeout: float = 30.0) -> dict:
    """Run every (case, command) in a forked child; classify failures."""
    import json
    import select
    import shutil
    import signal
    import time

    from fsmrac_cli.cli import app  # noqa: F401  (import once in the parent: children fork warm)
    from fsmrac_cli.parallel import warm_kernel

    warm_kernel()

    totals = {"inputs": 0, "checks": 0, "failed_checks": 0, "failed_inputs": 0, "traceback": 0, "hang": 0,
              "memory": 0, "exit": 0, "message": 0, "wrote": 0}
    failures = []
    for i, case in enumerate(cases):
        directory = work / f"case{i:04d}"
        shutil.rmtree(directory, ignore_errors=True)
        materialise(case, directory)
        totals["inputs"] += 1
        bad_input = False
        for command in case.commands or ("argv",):
            totals["checks"] += 1
            r, w = os.pipe()
            pid = os.fork()
            if pid == 0:
                os.close(r)
                _child(case, command, directory, w, int(memory_gb * (1 << 30)))
            os.close(w)
            started = time.monotonic()
            ready, _, _ = select.select([r], [], [], timeout)
            data = os.read(r, 1 << 16) if ready else b""
            os.close(r)
            if not ready:
                os.kill(pid, signal.SIGKILL)
            _, status = os.waitpid(pid, 0)
            if not data:
                kind = "hang" if not ready or os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGALRM else "memory"
                problems = [kind]
            else:
                report = json.loads(data)
                problems = report["problems"] + (["memory"] if report["memory"] else [])
            if problems:
                bad_input = True
                totals["failed_checks"] += 1
                for key, words in (("traceback", ("traceback",)), ("hang", ("hang",)), ("memory", ("memory",)),
                                   ("exit", ("exit code",)), ("wrote", ("wrote",)),
                                   ("message", ("message", "no 'error:'"))):
                    if any(p.startswith(words) for p in problems):
                        totals[key] += 1
                failures.append(f"{case.cls:10s} {case.label[:60]:60s} {command:8s} {'; '.join(problems)[:200]}"
                                f" ({time.monotonic() - started:.1f} s)")
        totals["failed_inputs"] += bad_input
        shutil.rmtree(directory, ignore_errors=True)
    return {"totals": totals, "failures": failures}


if __name__ == "__main__":  # pragma: no cover
    import argparse
    import json
    import sys
    import tempfile

    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--count", type=int, default=None)
    parser.add_argument("--only", default=None, help="substring of the case labels to keep")
    args = parser.parse_args()
    chosen = all_cases(args.seed, args.count)
    if args.only:
        chosen = [c for c in chosen if args.only in c.label or args.only == c.cls]
    with tempfile.TemporaryDirectory(prefix="fsmrac-fuzz-") as work:
        report = count(chosen, Path(work))
    print("\n".join(report["failures"]))
    print(json.dumps(report["totals"]), file=sys.stderr)
