"""HDF5 layout: opens with h5py and with xarray (h5netcdf), written atomically."""

import h5py
import numpy as np
import pytest
import yaml

from fsmrac_cli.running import simulate
from fsmrac_cli.simulation import SIGNALS
from fsmrac_cli.storage import read_result, write_result

from conftest import make


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    directory = tmp_path_factory.mktemp("run")
    result = simulate(make(duration=2.0))
    return result, write_result(result, directory / "test.h5")


def test_layout_with_h5py(run_file):
    result, path = run_file
    with h5py.File(path, "r") as f:
        assert f.attrs["status"] == "ok"
        assert np.isnan(f.attrs["diverged_at"])
        assert f.attrs["fsmrac_version"] == "0.1.0"
        assert (f.attrs["disturbance_seed"], f.attrs["noise_seed"]) == (1, 2)
        for key in ("python_version", "numpy_version", "numba_version"):
            assert f.attrs[key]
        config = yaml.safe_load(f["config"][()].decode())
        assert config["controller"]["kind"] == "fsmrac" and config["duration"] == 2.0
        signals = f["signals"]
        for name, (units, long_name) in SIGNALS.items():
            assert signals[name].attrs["units"] == units
            assert signals[name].attrs["long_name"] == long_name
            assert signals[name].shape == (2001,)
        assert signals["weights"].shape == (2001, 21)
        assert signals["roll_angle"].dims[0][0] == signals["time"]
        metrics = dict(f["metrics"].attrs)
        assert set(metrics) >= {"rms_error_deg", "max_error_deg", "rms_aileron_deg", "rms_estimation_error",
                                "final_weight_norm"}
        assert metrics["rms_error_deg"] == result.metrics["rms_error_deg"]


def test_layout_with_xarray(run_file):
    xr = pytest.importorskip("xarray")
    _, path = run_file
    with xr.open_dataset(path, engine="h5netcdf", group="signals") as ds:
        assert ds["roll_angle"].dims == ("time",)
        assert ds["weights"].dims == ("time", "basis")
        assert ds["roll_angle"].attrs["units"] == "rad"
        assert float(ds["time"][-1]) == pytest.approx(2.0)
    with xr.open_dataset(path, engine="h5netcdf") as root:
        assert root.attrs["status"] == "ok"


def test_round_trip_and_no_temporary_left(run_file):
    result, path = run_file
    back = read_result(path)
    np.testing.assert_array_equal(back["signals"]["roll_angle"], result.signals["roll_angle"])
    np.testing.assert_array_equal(back["weights"], result.weights)
    assert [p.name for p in path.parent.iterdir()] == ["test.h5"]


def test_a_failed_write_leaves_nothing(tmp_path, monkeypatch):
    import fsmrac_cli.storage as storage

    result = simulate(make(duration=0.1))

    def boom():
        raise RuntimeError("disk full")

    monkeypatch.setattr(storage, "versions", boom)
    with pytest.raises(RuntimeError):
        write_result(result, tmp_path / "x.h5")
    assert list(tmp_path.iterdir()) == []


def test_diverged_run_is_marked(tmp_path):
    result = simulate(make(controller={"kind": "fsmrac", "leakage": "gamma_sigma"}))
    path = write_result(result, tmp_path / "d.h5")
    with h5py.File(path, "r") as f:
        assert f.attrs["status"] == "diverged"
        assert f.attrs["diverged_at"] == pytest.approx(result.diverged_at)
