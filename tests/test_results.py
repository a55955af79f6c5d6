"""Results people can analyse: units in run files, the sweep cube, component listing,
the scenario schema, help texts."""

import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.running import simulate
from fsmrac_cli.simulation.recorded import METRICS
from fsmrac_cli.storage import write_result

from conftest import CONFIGS, make

runner = CliRunner()


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    directory = tmp_path_factory.mktemp("where-it-went")
    result = simulate(make(duration=1.0))
    return result, write_result(result, directory / "test.h5")


def test_metrics_carry_units_and_steps_is_an_integer(run_file):
    result, path = run_file
    assert result.metrics["steps"] == 10001 and isinstance(result.metrics["steps"], int)
    with h5py.File(path, "r") as f:
        metrics = f["metrics"]
        assert metrics["steps"][()] == 10001 and metrics["steps"].dtype == np.int64
        assert metrics.attrs["steps"].dtype == np.int64
        assert metrics["rms_error_deg"].attrs["units"] == "deg"
        assert metrics["rms_error_deg"][()] == result.metrics["rms_error_deg"]
        assert {name: metrics[name].attrs["units"] for name in METRICS} == {name: units for name, (units, _) in METRICS.items()}


def test_basis_labels_are_the_coordinate(run_file):
    xr = pytest.importorskip("xarray")
    _, path = run_file
    with xr.open_dataset(path, engine="h5netcdf", group="signals") as ds:
        assert list(ds["basis"].values[:3]) == ["1", "cos1", "cos2"] and ds["basis"].size == 21
        assert ds["weights"].sel(basis="sin10").shape == (1001,)
    with xr.open_dataset(path, engine="h5netcdf", group="metrics") as metrics:
        assert metrics["rms_error_deg"].attrs["units"] == "deg" and int(metrics["steps"]) == 10001


def test_stored_config_records_the_directory_actually_used(run_file):
    _, path = run_file
    with h5py.File(path, "r") as f:
        config = yaml.safe_load(f["config"][()].decode())
        assert config["output"]["dir"] == str(path.parent)
        assert f.attrs["output_dir"] == str(path.parent.resolve())
        assert f.attrs["controller_label"] == "FS-MRAC (σ leakage)"


def test_sweep_cube_opens_in_xarray(tmp_path):
    xr = pytest.importorskip("xarray")
    from fsmrac_cli.sweep import load_sweep
    from fsmrac_cli.sweep.run import run_sweep

    spec = load_sweep(CONFIGS / "challenge.yaml", ["actuator.omega=50.27,62.83", "sample_time=1e-4,1e-3",
                      "controller={kind: mfc},{kind: fsmrac, leakage: sigma}"], "0:2",
                      ["duration=1.0", "output.decimate=100"], tmp_path)
    from fsmrac_cli.plotting import recording
    from test_figures import look

    with recording() as figures:
        outcome = run_sweep(spec, workers=2)
    assert tmp_path / "summary.nc" in outcome.files
    assert sorted(p.name for p, _ in figures) == ["map_actuator_omega_sample_time.png",
                                                  "rms_error_deg_vs_actuator_omega.png", "rms_error_deg_vs_sample_time.png"]
    for path, fig in figures:  # the real sweep path: words from the runs' scenarios
        report = look(fig)
        if path.name == "map_actuator_omega_sample_time.png":
            assert report["titles"] == ["MFC", "FS-MRAC (σ leakage)"]
        else:
            assert any(text.endswith(", FS-MRAC (σ leakage)") for text in report["legend"]), report["legend"]
    with xr.open_dataset(tmp_path / "summary.nc") as cube:
        assert dict(cube.sizes) == {"actuator_omega": 2, "sample_time": 2, "controller": 2, "seed": 2}
        assert cube["actuator_omega"].attrs["units"] == "rad/s" and cube["sample_time"].attrs["units"] == "s"
        assert cube["rms_error_deg"].attrs["units"] == "deg" and cube["diverged_at"].attrs["units"] == "s"
        assert list(cube["controller_label"].values) == ["MFC", "FS-MRAC (σ leakage)"]
        assert cube.attrs["fsmrac_version"] == "0.1.0" and cube.attrs["sweep_file"].endswith("challenge.yaml")
        mean = cube.rms_error_deg.mean("seed").sel(actuator_omega=50.27)
        assert mean.dims == ("sample_time", "controller")
        # the ZOH MFC at 1 ms diverges: status says so, its metric is not averaged in
        mfc_slow = cube.sel(actuator_omega=50.27, sample_time=1e-3, controller="mfc")
        assert list(mfc_slow.status.values) == ["diverged", "diverged"]
        assert np.all(mfc_slow.diverged_at.values > 0) and np.all(np.isnan(mfc_slow.rms_error_deg.values))
        ok = [r for r in outcome.rows if r["status"] == "ok" and r["point"]["actuator.omega"] == 50.27
              and r["point"]["sample_time"] == 1e-4 and r["labels"]["controller"] == "mfc"]
        assert float(mean.sel(sample_time=1e-4, controller="mfc")) == pytest.approx(
            np.mean([r["rms_error_deg"] for r in ok]), rel=1e-12)


def test_list_components_from_the_registry():
    result = runner.invoke(app, ["list", "actuator"])
    assert result.exit_code == 0, result.output
    assert "second_order (default) - second-order aileron actuator (2.6)" in result.output
    assert re.search(r"omega +float +50 +rad/s +> 0 +natural frequency", result.output)
    listing = json.loads(runner.invoke(app, ["list", "--json"]).output)
    assert list(listing)[:6] == ["plant", "actuator", "command", "disturbance", "noise", "controller"]
    from fsmrac_cli.registry import FAMILIES

    assert len(listing) == len(FAMILIES)  # every registry, none twice
    fsmrac = next(c for c in listing["controller"] if c["kind"] == "fsmrac")
    assert fsmrac["title"] == "FS-MRAC"
    T = next(k for k in fsmrac["keys"] if k["key"] == "T")
    assert (T["type"], T["default"], T["units"], T["constraints"]) == ("float", 200.0, "s", "> 0")
    bad = runner.invoke(app, ["list", "controlers"])
    assert bad.exit_code == 2
    assert "no such component family; did you mean 'controller'?" in bad.stderr


def test_schema_validates_every_shipped_config_and_rejects_typos():
    jsonschema = pytest.importorskip("jsonschema")
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.output)
    jsonschema.Draft202012Validator.check_schema(schema)
    files = sorted(CONFIGS.glob("*.yaml")) + sorted((CONFIGS / "ci").glob("*.yaml"))
    assert len(files) >= 10
    for path in files:
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)
    for bad in ({"controller": {"kind": "fsmrac", "gama": 1}}, {"duration": -1.0}, {"actuator": {"omega": "fast"}},
                {"controller": {"kind": "pid"}}, {"durration": 5}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)


def test_help_shows_metavars_not_python_types():
    for command in ("run", "sweep", "validate", "compare", "batch", "analyze", "list"):
        text = runner.invoke(app, [command, "--help"], terminal_width=120).output
        assert "list[" not in text and "<path>" not in text and "<str>" not in text, (command, text)
    text = runner.invoke(app, ["sweep", "--help"], terminal_width=120).output
    assert "--grid KEY=VALUES" in text and "--seeds SEEDS" in text and "--workers N" in text


def test_plural():
    from fsmrac_cli.cli.common import plural

    assert (plural(1, "plot"), plural(0, "plot"), plural(5, "plot")) == ("1 plot", "0 plots", "5 plots")


def test_run_reports_plots_with_the_right_plural(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"name": "s", "duration": 0.5, "controller": {"kind": "mfc"}}))
    result = runner.invoke(app, ["run", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output
    assert "s.h5 and 4 plots" in " ".join(result.output.split())
    assert not Path(tmp_path / "o" / "s_weights.png").exists()


def test_compound_unit_suffixes_name_their_units():
    """A key ending in _deg_s or _ft_s is in deg/s or ft/s, not in seconds."""
    from fsmrac_cli.plant.actuator import SecondOrderActuatorConfig
    from fsmrac_cli.quantities import field_quantity
    from fsmrac_cli.signals.turbulence import DrydenRollConfig

    assert field_quantity(SecondOrderActuatorConfig, "rate_limit_deg_s").units == "deg/s"
    assert field_quantity(DrydenRollConfig, "airspeed_ft_s").units == "ft/s"
    assert field_quantity(DrydenRollConfig, "span_ft").units == "ft"
    assert field_quantity(SecondOrderActuatorConfig, "limit_deg").units == "deg"
