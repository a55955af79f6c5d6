"""Sweeps: specification, Cartesian product, resume, failures, summary, plots, Dask."""

import csv
import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.sweep import load_sweep, parse_axis, parse_seeds
from fsmrac_cli.sweep.execute import execute
from fsmrac_cli.sweep.run import run_sweep

from conftest import CONFIGS

runner = CliRunner()
SHORT = ["duration=1.0", "output.decimate=100"]


def test_axis_and_seed_parsing():
    assert parse_axis("sample_time=1e-4,1e-3").values == (1e-4, 1e-3)
    assert parse_axis("controller={kind: mfc},{kind: mrac, gamma: 2}").values == ({"kind": "mfc"}, {"kind": "mrac", "gamma": 2})
    np.testing.assert_allclose(parse_axis("x=logspace(-2, 2, 5)").values, [0.01, 0.1, 1, 10, 100])
    assert parse_axis("x=linspace(0, 1, 3)").values == (0.0, 0.5, 1.0)
    assert parse_seeds("0:4") == (0, 1, 2, 3)
    assert parse_seeds("[3, 7]") == (3, 7)
    assert parse_seeds(3) == (0, 1, 2)
    with pytest.raises(ConfigError, match="START:STOP"):
        parse_seeds("5:2")


def test_cartesian_product_and_seeds(tmp_path):
    spec = load_sweep(CONFIGS / "challenge.yaml", ["sample_time=1e-4,1e-3", "actuator.omega=40,50,60"], "0:2",
                      SHORT, tmp_path)
    assert len(spec.runs) == 12
    assert len({run.key for run in spec.runs}) == 12
    run = next(r for r in spec.runs if r.point == {"sample_time": 1e-3, "actuator.omega": 60} and r.seed == 1)
    assert run.scenario.sample_time == 1e-3 and run.scenario.actuator.omega == 60
    assert run.scenario.disturbance.seed == 1 and run.scenario.noise.seed == 1
    assert run.scenario.duration == 1.0 and run.scenario.output.plots is False


def test_runs_share_their_equal_sections_and_each_stays_its_own_scenario(tmp_path):
    """A sweep's runs hold one object per distinct section (spec.share_sections), and their job
    dicts one dict per section object (spec.job_dict): what the forked workers count again in
    their resident memory. Sharing changes no value of any run."""
    from fsmrac_cli.config import validate_scenario
    from fsmrac_cli.sweep.spec import job_dict

    spec = load_sweep(CONFIGS / "challenge.yaml", ["actuator.omega=40,50"], "0:3", SHORT, tmp_path)
    runs = {(r.point["actuator.omega"], r.seed): r.scenario for r in spec.runs}
    assert runs[40, 0].plant is runs[50, 2].plant and runs[40, 0].controller is runs[40, 1].controller
    assert runs[40, 0].actuator is runs[40, 2].actuator and runs[40, 0].actuator is not runs[50, 0].actuator
    assert runs[40, 0].disturbance is runs[50, 0].disturbance and runs[40, 0].disturbance is not runs[40, 1].disturbance
    assert [r.scenario.disturbance.seed for r in spec.runs] == [0, 1, 2, 0, 1, 2]
    assert len({r.scenario.name for r in spec.runs}) == 6
    for run in spec.runs:  # each is the scenario its own dict validates to
        assert validate_scenario(run.scenario.to_dict(), tmp_path / "x.yaml") == run.scenario
    dumped: dict = {}
    jobs = [job_dict(r.scenario, dumped) for r in spec.runs]
    assert [json.dumps(j) for j in jobs] == [json.dumps(r.scenario.to_dict()) for r in spec.runs]  # keys in order too
    assert jobs[0]["plant"] is jobs[5]["plant"] and jobs[0]["noise"] is not jobs[1]["noise"]


def test_a_sweep_validates_each_section_mapping_once(tmp_path, monkeypatch):
    """The runs of a sweep point share the mappings of the sections no seed changes, and
    validate_scenario's memo validates each mapping once (the test above: each run is still the
    scenario its own dict validates to); the seeded sections are each run's own."""
    from fsmrac_cli.components import COMPONENTS

    calls = {field: 0 for field in ("plant", "actuator", "disturbance", "noise")}
    for field in calls:
        registry = COMPONENTS[field][0]
        for spec in registry:
            def counted(cls, obj, *args, _field=field, _model=spec.config_model,
                        _validate=spec.config_model.model_validate.__func__, **kwargs):
                calls[_field] += cls is _model
                return _validate(cls, obj, *args, **kwargs)
            monkeypatch.setattr(spec.config_model, "model_validate", classmethod(counted))
    spec = load_sweep(CONFIGS / "challenge.yaml", ["actuator.omega=40,50"], "0:3", SHORT, tmp_path)
    assert len(spec.runs) == 6
    assert calls == {"plant": 2, "actuator": 2, "disturbance": 6, "noise": 6}  # once a point; once a run


def test_sections_equal_in_json_but_not_in_value_are_not_shared():
    """A field typed as a base class that holds a subclass dumps the base's fields only: two
    such sections read alike in JSON and must still stay apart."""
    from pydantic import BaseModel, ConfigDict

    from fsmrac_cli.sweep.spec import share_sections

    class Part(BaseModel):
        model_config = ConfigDict(frozen=True)
        kind: str = "part"

    class Gain(Part):
        gain: float = 1.0

    class Holder(BaseModel):
        model_config = ConfigDict(frozen=True)
        part: Part

    class Run(BaseModel):
        model_config = ConfigDict(frozen=True)
        name: str
        held: Holder

    pool: dict = {}
    one, two, again = (share_sections(Run(name="r", held=Holder(part=Gain(gain=g))), f"r{g}", pool)
                       for g in (1.0, 2.0, 1.0))
    assert one.held.model_dump_json() == two.held.model_dump_json()  # the JSON cannot tell them apart
    assert (one.held.part.gain, two.held.part.gain, again.held.part.gain) == (1.0, 2.0, 1.0)
    assert again.held is one.held and two.held is not one.held and again.name == "r1.0"


def test_bad_point_is_reported_before_running(tmp_path):
    with pytest.raises(ConfigError, match=r"sample_time: must be an integer multiple.*sweep point sample_time=0.00015"):
        load_sweep(CONFIGS / "challenge.yaml", ["sample_time=1e-4,1.5e-4"], None, SHORT, tmp_path)


def test_shipped_sweep_files_resolve():
    sizes = {}
    for path in sorted((CONFIGS / "sweeps").glob("*.yaml")):
        sizes[path.stem] = len(load_sweep(path).runs)
    assert sizes == {"actuator": 36, "actuator_sample_time": 24, "delay_gamma": 16, "dryden": 36, "gusts": 9, "monte_carlo": 96,
                     "sample_time": 24, "gust_spectrum": 648, "readings_actuator": 432, "readings_challenge": 768,
                     "readings_no_gust": 64, "readings_sample_time": 576, "readings_wing_rock": 256,
                     "readings_wing_rock_no_gust": 64}


def test_sweep_runs_resumes_and_summarises(tmp_path):
    spec = load_sweep(CONFIGS / "challenge.yaml", ["sample_time=1e-4,1e-3",
                      "controller={kind: mfc},{kind: fsmrac, leakage: sigma}"], None, SHORT, tmp_path)
    first = run_sweep(spec, workers=2)
    assert (first.ran, first.skipped) == (4, 0)
    statuses = {(r["sample_time"], r["controller"]): r["status"] for r in first.rows}
    assert statuses[("0.001", "mfc")] == "diverged"  # the ZOH MFC at 1 ms
    assert statuses[("0.0001", "fsmrac(leakage=sigma)")] == "ok"
    files = sorted(p.name for p in (tmp_path / "runs").iterdir())
    assert files == sorted(f"{r.key}.h5" for r in spec.runs)
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").iterdir()}
    again = run_sweep(load_sweep(CONFIGS / "challenge.yaml", ["sample_time=1e-4,1e-3",
                      "controller={kind: mfc},{kind: fsmrac, leakage: sigma}"], None, SHORT, tmp_path), workers=2)
    assert (again.ran, again.skipped) == (0, 4)
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").iterdir()} == stamps
    with open(tmp_path / "summary.csv") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 4 and {"sample_time", "controller", "status", "rms_error_deg", "diverged_at"} <= set(table[0])
    with h5py.File(tmp_path / "summary.h5") as f:
        assert f["summary/status"].shape == (4,)
        np.testing.assert_array_equal(np.sort(f["summary/sample_time_value"][()]), [1e-4, 1e-4, 1e-3, 1e-3])
    assert (tmp_path / "map_sample_time_controller.png").exists() is False
    assert (tmp_path / "rms_error_deg_vs_sample_time.png").exists()


def test_a_completed_run_survives_an_interrupted_sweep(tmp_path):
    spec = load_sweep(CONFIGS / "challenge.yaml", ["actuator.omega=40,50,60"], None, SHORT, tmp_path)
    done = []

    def stop_after_first(count, total):
        if count == 1:
            done.append(count)
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, workers=1, progress=lambda c, t: stop_after_first(c, t) if c else None)
    complete = list((tmp_path / "runs").glob("*.h5"))
    assert len(complete) == 1
    with open(tmp_path / "summary.csv") as f:
        assert len(list(csv.DictReader(f))) == 1
    resumed = run_sweep(load_sweep(CONFIGS / "challenge.yaml", ["actuator.omega=40,50,60"], None, SHORT, tmp_path),
                        workers=1)
    assert (resumed.ran, resumed.skipped) == (2, 1)


def test_the_local_workers_take_the_scenarios_the_sweep_validated_and_others_validate_the_dicts(tmp_path, monkeypatch):
    """A sweep hands execute its validated scenarios by key: the runs in this process and in the
    forked workers use them as they are, so no job dict is validated a second time; jobs without
    one (another caller, a spawned or Dask worker) are validated from their dicts."""
    import fsmrac_cli.config as config

    def refuse(data, source="<scenario>"):
        raise RuntimeError("validated again")

    monkeypatch.setattr(config, "scenario_from_dict", refuse)
    for workers in (1, 2):
        outcome = run_sweep(load_sweep(CONFIGS / "challenge.yaml", [], "0:3", SHORT, tmp_path / str(workers)),
                            workers=workers, plots=False)
        assert [r["status"] for r in outcome.rows] == ["ok"] * 3
    spec = load_sweep(CONFIGS / "challenge.yaml", [], "0:1", SHORT, tmp_path / "plain")
    job = (spec.runs[0].key, spec.runs[0].scenario.to_dict(), str(tmp_path / "plain.h5"))
    assert execute([job], "test", workers=1)[job[0]]["message"] == "RuntimeError: validated again"


def test_a_run_that_raises_is_recorded_and_the_rest_go_on(tmp_path):
    good = load_sweep(CONFIGS / "challenge.yaml", [], None, SHORT, tmp_path).runs[0].scenario.to_dict()
    bad = dict(good, controller={"kind": "no-such-controller"})
    rows = execute([("a", bad, str(tmp_path / "a.h5")), ("b", good, str(tmp_path / "b.h5"))], "test", workers=1)
    assert rows["a"]["status"] == "failed" and "no-such-controller" in rows["a"]["message"]
    assert rows["b"]["status"] == "ok" and (tmp_path / "b.h5").exists() and not (tmp_path / "a.h5").exists()


def test_dask_localcluster_gives_the_local_pool_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    axes = ["sample_time=1e-4,1e-3", "controller={kind: mrac},{kind: fsmrac, leakage: sigma}"]
    local = run_sweep(load_sweep(CONFIGS / "challenge.yaml", axes, None, SHORT, tmp_path / "local"), workers=2,
                      plots=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(load_sweep(CONFIGS / "challenge.yaml", axes, None, SHORT, tmp_path / "dask"),
                           scheduler=cluster.scheduler_address, plots=False)
    assert remote.ran == 4
    fields = ["status", "rms_error_deg", "max_error_deg", "rms_aileron_deg", "rms_estimation_error", "final_weight_norm"]
    by_key = {r["key"]: r for r in local.rows}
    for row in remote.rows:
        assert [row[f] for f in fields] == [by_key[row["key"]][f] for f in fields]
    for path in (tmp_path / "local" / "runs").glob("*.h5"):
        with h5py.File(path) as a, h5py.File(tmp_path / "dask" / "runs" / path.name) as b:
            np.testing.assert_array_equal(a["signals/roll_angle"][()], b["signals/roll_angle"][()])


def test_cli_sweep_json_and_bad_grid(tmp_path):
    args = ["sweep", str(CONFIGS / "challenge.yaml"), "--grid", "actuator.omega=40,50", "--seeds", "0:2",
            "--set", "duration=1.0", "--set", "output.decimate=100", "--out", str(tmp_path), "--json", "--workers", "1"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    payload = json.loads(result.stdout)
    assert (payload["runs"], payload["ran"], payload["ok"]) == (4, 4, 4)
    assert str(tmp_path / "rms_error_deg_vs_actuator_omega.png") in payload["files"]
    result = runner.invoke(app, ["sweep", str(CONFIGS / "challenge.yaml"), "--grid", "controller.N=0", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert "controller.N: input should be greater than or equal to 1, got 0" in result.stderr
    assert not (tmp_path / "x").exists()


def test_cli_batch_gates(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text(f"extends: {CONFIGS / 'challenge.yaml'}\nname: good\nduration: 1.0\n"
                    "output: {plots: false, decimate: 100}\nexpect: {status: ok, rms_error_deg: {max: 10}}\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"extends: {CONFIGS / 'challenge.yaml'}\nname: bad\nduration: 1.0\n"
                   "output: {plots: false, decimate: 100}\nexpect: {rms_error_deg: {max: 1.0e-9}}\n")
    junit = tmp_path / "report.xml"
    result = runner.invoke(app, ["batch", str(good), "--junit", str(junit), "--out", str(tmp_path / "b"), "--workers", "1"])
    assert result.exit_code == 0, result.output
    assert 'tests="1" failures="0"' in junit.read_text()
    result = runner.invoke(app, ["batch", str(good), str(bad), "--junit", str(junit), "--out", str(tmp_path / "b"), "--workers", "1"])
    assert result.exit_code == 1
    text = junit.read_text()
    assert 'tests="2" failures="1"' in text and "rms_error_deg = " in text and "expected &lt;= 1e-09" in text
    typo = tmp_path / "typo.yaml"
    typo.write_text("name: t\ncontroller: {kind: mfc}\nexpect: {rms_eror_deg: {max: 1}}\n")
    result = runner.invoke(app, ["batch", str(typo)])
    assert result.exit_code == 2 and "expect.rms_eror_deg: extra inputs are not permitted" in result.stderr


def _dies_on_40(task, source):
    import os

    from fsmrac_cli.sweep import execute as module

    if any(data["actuator"]["omega"] == 40.0 for _, data, _ in task):
        os._exit(1)  # a worker killed in the middle of a sweep
    return module._original_run_task(task, source)


def test_a_killed_worker_leaves_the_sweep_resumable(tmp_path, monkeypatch):
    import multiprocessing

    from fsmrac_cli.sweep import execute as module

    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("the injected failure needs fork-started workers")
    axes = ["actuator.omega=30,40,50,60"]
    monkeypatch.setattr(module, "_original_run_task", module.run_task, raising=False)
    monkeypatch.setattr(module, "run_task", _dies_on_40)
    broken = run_sweep(load_sweep(CONFIGS / "challenge.yaml", axes, None, SHORT, tmp_path), workers=2, plots=False)
    failed = [r for r in broken.rows if r["status"] == "failed"]
    assert failed and all("worker process died" in r["message"] for r in failed)
    # a run whose worker was torn down after its atomic rename is complete on disk
    lost = [r for r in failed if not Path(r["file"]).exists()]
    complete = {p.name for p in (tmp_path / "runs").glob("*.h5")}
    assert lost and len(complete) == 4 - len(lost)
    monkeypatch.undo()
    resumed = run_sweep(load_sweep(CONFIGS / "challenge.yaml", axes, None, SHORT, tmp_path), workers=2, plots=False)
    assert (resumed.ran, resumed.skipped) == (len(lost), 4 - len(lost))
    assert all(r["status"] == "ok" for r in resumed.rows)
    assert complete <= {p.name for p in (tmp_path / "runs").glob("*.h5")}


def _shaped_task(controller: str, index: int) -> list:
    return [(f"{controller}-{index}", {"controller": {"kind": controller, "gain": 0.1 * index}}, f"{index}.h5")]


def test_a_pool_starts_on_the_first_task_of_every_shape_in_plan_order():
    """The workers compile different structures side by side rather than one structure twice."""
    from fsmrac_cli.sweep.execute import shape_key, shapes_first

    tasks = [_shaped_task("mrac", 0), _shaped_task("mrac", 1), _shaped_task("fsmrac", 2), _shaped_task("mfc", 3),
             _shaped_task("fsmrac", 4)]
    ordered = shapes_first(tasks)
    assert [t[0][0] for t in ordered] == ["mrac-0", "fsmrac-2", "mfc-3", "mrac-1", "fsmrac-4"]
    assert len({shape_key(t[0][1]) for t in ordered[:3]}) == 3


def test_a_large_sweep_that_keeps_the_default_fused_multiply_adds_is_told_of_the_simd_lanes(tmp_path):
    """Alike runs share SIMD lanes only without fused multiply-adds (docs/engine.md): a sweep of two
    lane groups or more that keeps the default hears of it once; one that set the rounding does not."""
    from fsmrac_cli.sweep.execute import runs_off_the_lanes

    def scenarios(seeds, *sets):
        return [run.scenario for run in load_sweep(CONFIGS / "challenge.yaml", [], seeds, list(sets), tmp_path).runs]

    assert runs_off_the_lanes(scenarios("0:32")) == 32
    assert runs_off_the_lanes(scenarios("0:31")) == 0  # under two groups of 16
    assert runs_off_the_lanes(scenarios("0:32", "simulation.fused_multiply_add=true")) == 0  # chosen, not default
    assert runs_off_the_lanes(scenarios("0:32", "simulation.fused_multiply_add=false")) == 0  # on the lanes already
    note = ("note: 32 runs keep the default simulation.fused_multiply_add: true, so alike runs run one after another; "
            "with --set simulation.fused_multiply_add=false they share SIMD lanes, 16 at a time")
    args = ["sweep", str(CONFIGS / "challenge.yaml"), "--seeds", "0:32", "--set", "duration=0.01", "--no-plots",
            "--workers", "1", "--no-progress"]
    told = runner.invoke(app, [*args, "--out", str(tmp_path / "default")])
    assert told.exit_code == 0, told.output
    assert told.stderr.count(note) == 1
    chosen = runner.invoke(app, [*args, "--out", str(tmp_path / "chosen"), "--set", "simulation.fused_multiply_add=true"])
    assert chosen.exit_code == 0, chosen.output
    assert "fused_multiply_add" not in chosen.stderr


def test_a_later_pool_of_the_process_starts_with_the_kernels_an_earlier_pool_ran(tmp_path, monkeypatch):
    """A sweep of several structures leaves their compiling to the workers; once a pool of this process
    has run a structure, its kernel is on disk, and the parent loads it before forking the next pool
    (reproduce runs a dozen sweeps of the same few structures)."""
    import fsmrac_cli.sweep.execute as execute_module
    from fsmrac_cli.sweep.spec import job_dict

    warmed = []
    monkeypatch.setattr(execute_module, "_POOLED_SHAPES", set())
    monkeypatch.setattr(execute_module, "warm_kernel", lambda samples: warmed.append([s["controller"]["kind"] for s in samples]))

    def jobs(name, controllers):
        spec = load_sweep(CONFIGS / "challenge.yaml", [f"controller={controllers}"], None,
                          ["duration=0.01", "output.decimate=10"], tmp_path / name)
        (tmp_path / name).mkdir()
        return [(run.key, job_dict(run.scenario, {}), str(tmp_path / name / f"{run.key}.h5")) for run in spec.runs]

    first = execute(jobs("first", "{kind: mfc},{kind: mrac}"), "test", workers=2)
    assert warmed == [] and sorted(row["status"] for row in first.values()) == ["ok", "ok"]
    again = execute(jobs("again", "{kind: mfc},{kind: mrac},{kind: fsmrac}"), "test", workers=2)
    assert warmed == [["mfc", "mrac"]] and sorted(row["status"] for row in again.values()) == ["ok", "ok", "ok"]
