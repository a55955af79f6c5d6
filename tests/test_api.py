"""The Python API: docstring examples and the examples of docs/api.md run here."""

import doctest
import re

import numpy as np
import pytest

from fsmrac_cli import api

from conftest import ROOT

xr = pytest.importorskip("xarray")


def test_docstring_examples(monkeypatch):
    import fsmrac_cli.api as module

    monkeypatch.chdir(ROOT)  # the examples name configs/ from a checkout
    outcome = doctest.testmod(module, extraglobs={"api": api}, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert outcome.attempted >= 8 and outcome.failed == 0


def _python_blocks(page: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(), flags=re.S)


def test_docs_python_api_page_runs(tmp_path, monkeypatch, capsys):
    blocks = _python_blocks("docs/api.md")
    assert len(blocks) == 2
    (tmp_path / "configs").symlink_to(ROOT / "configs")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "docs/api.md", "exec"), namespace)
    ds, cube, table, first = namespace["ds"], namespace["cube"], namespace["table"], namespace["first"]
    assert ds.attrs["status"] == "ok" and ds.sizes["time"] == 5001 and int(ds.steps) == 50001
    assert namespace["cos1"].dims == ("time",)
    assert dict(cube.sizes) == {"actuator_omega": 2, "controller": 2, "seed": 2}
    assert list(table.controller.values) == ["mfc", "fsmrac(leakage=sigma)"] and np.all(table.values > 0)
    assert (tmp_path / "results/sweeps/api-example/summary.nc").exists()
    assert first.attrs["status"] in ("ok", "diverged") and first.roll_angle.attrs["units"] == "rad"
    printed = capsys.readouterr().out
    assert "ok FS-MRAC (σ leakage)" in printed and "deg" in printed


def test_simulate_matches_the_run_file(tmp_path):
    scenario = api.load(ROOT / "configs/challenge.yaml", ["duration=1.0"])
    memory = api.simulate(scenario)
    output = api.run_scenario(scenario, tmp_path, plots=False)
    stored = api.open_run(output.file)
    for name in ("roll_angle", "weights", "adaptive_input"):
        np.testing.assert_array_equal(memory[name].values, stored[name].values)
    assert float(memory.rms_error_deg) == float(stored.rms_error_deg)
    assert list(stored.basis.values) == list(memory.basis.values)
    # runs concatenate along a new dimension, metrics included
    both = xr.concat([memory, stored], dim="run")
    assert both.rms_error_deg.dims == ("run",)


def test_bad_override_is_a_config_error():
    from fsmrac_cli.errors import ConfigError

    with pytest.raises(ConfigError, match=r"controller\.gama"):
        api.load(ROOT / "configs/challenge.yaml", {"controller.gama": 1})
