"""Components from other distributions (issue 20): a plug-in distribution built in a
temporary directory (a dist-info with entry_points.txt on PYTHONPATH) registers an
update rule and an analysis; its law runs through ``fsmrac run`` to HDF5; ``fsmrac list``
says where each component came from; broken plug-ins are reported by name and stop
neither the others nor the command; removed, its law is an unknown kind again."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

from fsmrac_cli import plugins
from fsmrac_cli.registry import FAMILIES, PACKAGE

from conftest import CONFIGS, ROOT

FSMRAC = Path(sys.executable).parent / "fsmrac"

PLUGIN = '''
"""A gradient update rule W+ = W + gamma dt s beta (the sigma rule with sigma = 0) and an analysis."""
from typing import Literal

from fsmrac_cli.analysis.extra import ANALYSES
from fsmrac_cli.controllers import UPDATES
from fsmrac_cli.schema import ComponentConfig
from fsmrac_cli.simulation.blocks import Block


class GradientConfig(ComponentConfig):
    kind: Literal["toy_gradient"] = "toy_gradient"


class Gradient(Block):
    def __init__(self, config, gamma, sample_time):
        self.config, self.a, self.c = config, 1.0, gamma * sample_time

    def params(self):
        return {"c": self.c}

    def code(self):
        return {"sample": ("{wn2} = 0.0\\n"
                           "for i in range({W}.shape[0]):\\n"
                           "    {W}[i] += {c} * {s} * {beta}[i]\\n"
                           "    {wn2} += {W}[i] * {W}[i]")}


class StepsConfig(ComponentConfig):
    kind: Literal["toy_steps"] = "toy_steps"
    per: float = 1.0


UPDATES.register("toy_gradient", GradientConfig, lambda config, gamma, dt: Gradient(config, gamma, dt),
                 "gradient rule without leakage (plug-in test)")
ANALYSES.register("toy_steps", StepsConfig, lambda options, scenario: {"plant_steps": scenario.n_steps * options.per},
                  "plant steps of the run (plug-in test)")
'''

TAKEN = '''
from typing import Literal

from fsmrac_cli.schema import ComponentConfig
from fsmrac_cli.signals import NOISES
from fsmrac_cli.plant import ACTUATORS


class Half(ComponentConfig):
    kind: Literal["toy_half"] = "toy_half"


def register():
    NOISES.register("toy_half", Half, lambda config: None, "registered, then rolled back")
    ACTUATORS.register("second_order", Half, lambda config: None, "a name the package has")
'''


def _distribution(site: Path, name: str, version: str, entry_points: str, modules: dict) -> None:
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text("[fsmrac.components]\n" + textwrap.dedent(entry_points))
    for module, text in modules.items():
        (site / f"{module}.py").write_text(text)


@pytest.fixture
def site(tmp_path):
    site = tmp_path / "site"
    _distribution(site, "fsmrac-toy-plugin", "0.1", "toy = fsmrac_toy_plugin\n", {"fsmrac_toy_plugin": PLUGIN})
    _distribution(site, "fsmrac-broken", "0.2", """\
        missing = fsmrac_missing_module
        taken = fsmrac_taken:register
    """, {"fsmrac_taken": TAKEN})
    yield site
    shutil.rmtree(site, ignore_errors=True)


def _fsmrac(site: Path, *args, cwd: Path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(site), os.environ.get("PYTHONPATH")]))}
    env.pop(plugins._REPORTED, None)
    return subprocess.run([str(FSMRAC), *map(str, args)], env=env, cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def _scenario(tmp_path: Path, update: str) -> Path:
    path = tmp_path / f"{update.split(',')[0].split(':')[-1].strip(' }')}.yaml"
    path.write_text(f"extends: {CONFIGS / 'base.yaml'}\nname: {path.stem}\nduration: 0.5\n"
                    f"controller: {{kind: adaptive, basis: [state], gamma: 10.0, update: {update}}}\n"
                    "output: {plots: false, decimate: 100}\n")
    return path


BROKEN = [
    "fsmrac: warning: plug-in 'missing' (fsmrac_missing_module, from fsmrac-broken 0.2) failed to load: "
    "ModuleNotFoundError: No module named 'fsmrac_missing_module'; its components are not available. "
    "Fix: repair or uninstall fsmrac-broken.",
    "fsmrac: warning: plug-in 'taken' (fsmrac_taken:register, from fsmrac-broken 0.2) failed to load: "
    "ValueError: actuator component 'second_order' is already registered (by fsmrac); its components are not "
    "available. Fix: repair or uninstall fsmrac-broken.",
]


def test_a_plug_in_law_runs_to_hdf5_and_broken_plug_ins_stop_nothing(site, tmp_path):
    scenario = _scenario(tmp_path, "{kind: toy_gradient}")
    done = _fsmrac(site, "run", scenario, "--out", tmp_path / "out", "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert [line for line in done.stderr.splitlines() if line.startswith("fsmrac:")] == BROKEN
    assert json.loads(done.stdout)["status"] == "ok"
    # the same law spelled with the package's sigma rule (sigma = 0: a = 1, c = gamma dt)
    same = _scenario(tmp_path, "{kind: sigma, sigma: 0.0}")
    assert _fsmrac(site, "run", same, "--out", tmp_path / "out", "--json", cwd=tmp_path).returncode == 0
    with h5py.File(tmp_path / "out" / "toy_gradient.h5") as mine, h5py.File(tmp_path / "out" / "sigma.h5") as theirs:
        assert "toy_gradient" in mine["config"][()].decode()
        weights = mine["signals/weights"][()]
        assert np.abs(weights).max() > 1e-6  # it adapted
        np.testing.assert_allclose(weights, theirs["signals/weights"][()], rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(mine["signals/roll_angle"][()], theirs["signals/roll_angle"][()],
                                   rtol=1e-9, atol=1e-15)

    listing = _fsmrac(site, "list", "--json", cwd=tmp_path)
    assert listing.returncode == 0, listing.stderr
    data = json.loads(listing.stdout)
    origins = {(family, c["kind"]): c["origin"] for family, specs in data.items() for c in specs}
    assert origins[("update_rule", "toy_gradient")] == "plug-in fsmrac-toy-plugin 0.1"
    assert origins[("analysis", "toy_steps")] == "plug-in fsmrac-toy-plugin 0.1"
    assert origins[("update_rule", "sigma")] == origins[("controller", "fsmrac")] == PACKAGE
    assert ("noise", "toy_half") not in origins  # the broken plug-in's first registration was rolled back

    text = _fsmrac(site, "list", "update_rule", cwd=tmp_path)
    assert "  toy_gradient - gradient rule without leakage (plug-in test)  [plug-in fsmrac-toy-plugin 0.1]" \
        in text.stdout.splitlines()
    assert "  sigma - sigma-modification with exact leakage (4.29)" in text.stdout.splitlines()
    assert text.stdout.splitlines()[-4:] == [
        "plug-ins (entry points fsmrac.components):",
        "  missing (fsmrac_missing_module) from fsmrac-broken 0.2: failed: ModuleNotFoundError: No module named "
        "'fsmrac_missing_module'",
        "  taken (fsmrac_taken:register) from fsmrac-broken 0.2: failed: ValueError: actuator component "
        "'second_order' is already registered (by fsmrac)",
        "  toy (fsmrac_toy_plugin) from fsmrac-toy-plugin 0.1: analysis toy_steps, update_rule toy_gradient",
    ]

    analysis = _fsmrac(site, "analyze", scenario, "--out", tmp_path / "analysis", "--json", cwd=tmp_path)
    assert analysis.returncode == 0, analysis.stderr[-2000:]
    assert json.loads(analysis.stdout)["analyses"] == {"toy_steps": {"plant_steps": 5000.0}}

    shutil.rmtree(site)  # uninstalled: the kind is unknown again, exit 2, nothing written
    gone = _fsmrac(site, "run", scenario, "--out", tmp_path / "gone", cwd=tmp_path)
    assert gone.returncode == 2
    assert "unknown update rule kind 'toy_gradient'" in gone.stderr
    assert not (tmp_path / "gone").exists()


def test_plug_ins_load_once_and_a_failure_rolls_back_what_it_registered(site, monkeypatch):
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setattr(plugins, "PLUGINS", [])
    monkeypatch.setattr(plugins, "_DONE", [])
    monkeypatch.setenv(plugins._REPORTED, "1")  # no stderr lines in this process
    before = {family: registry.names() for family, registry in FAMILIES.items()}
    try:
        loaded = plugins.load()
        assert [(p.name, p.distribution, p.version, p.components) for p in loaded] == [
            ("missing", "fsmrac-broken", "0.2", []),
            ("taken", "fsmrac-broken", "0.2", []),
            ("toy", "fsmrac-toy-plugin", "0.1", [("update rule", "toy_gradient"), ("analysis", "toy_steps")]),
        ]
        assert plugins.load() is loaded  # once per process
        assert plugins.problems() == [line.removeprefix("fsmrac: warning: ") for line in BROKEN]
        assert FAMILIES["noise"].names() == before["noise"]
        assert FAMILIES["update rule"].get("toy_gradient").origin == "plug-in fsmrac-toy-plugin 0.1"
    finally:
        for family, registry in FAMILIES.items():
            for name in set(registry.names()) - set(before.get(family, [])):
                registry.unregister(name)
        for module in ("fsmrac_toy_plugin", "fsmrac_taken"):
            sys.modules.pop(module, None)


def test_no_plug_ins_with_the_switch_off(site, tmp_path, monkeypatch):
    monkeypatch.setenv(plugins.DISABLE, "1")
    done = _fsmrac(site, "list", "update_rule", cwd=tmp_path)
    assert done.returncode == 0 and "toy_gradient" not in done.stdout and "warning" not in done.stderr
