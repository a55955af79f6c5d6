"""The runs behind the report: the shipped single scenarios, the sweeps, the seeded readings sweeps,
and how a chapter finds a run among their rows.

:class:`Jobs` runs (resumably: a sweep run whose file is complete is reused) and counts what it ran;
:meth:`Jobs.gather` runs what several chapters share and returns it as :class:`Shared`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import h5py
import numpy as np

from ..config import load_scenario
from ..plant.presets import PRESETS
from ..plotting import DEG
from ..storage import check_writable, read_result
from ..sweep import load_sweep
from ..sweep.execute import execute
from ..sweep.run import run_sweep

ROOT = Path(__file__).resolve().parents[2]

SINGLE = (
    "mfc_clean_step", "mfc_wingrock_step", "mfc_wingrock_noise_step", "mfc_wingrock_noise_sine",
    "mfc_challenge_step", "mfc_challenge_sine", "mrac_challenge_step", "mrac_challenge_sine",
    "mrac_wingrock_noise_step", "fsmrac_challenge_step", "fsmrac_challenge_sine", "fsmrac_challenge_step_as_written",
)

#: Seeds of every verdict that compares controllers on a random signal, and of the
#: single-controller verdicts and the gust study (fewer: cost; stated in the report).
COMPARE_SEEDS, SINGLE_SEEDS, STUDY_SEEDS = 32, 16, 8
SHAPES = ("lowpass", "resonant", "bandpass")
#: The wing-rock reading with the cubic term on phi (LITERATURE.md §1), the engine's plant preset; varied
#: one at a time from the defaults (low-pass gust), so it appears as one more row of the gust-shape tables.
PHI_PRESET = "thesis_cubic_phi"
PHI = "cubic on phi (low-pass gust)"
WING_ROCK_MFC = ("mfc_wingrock_step", "mfc_wingrock_noise_step", "mfc_wingrock_noise_sine")
SIGMA, AS_PRINTED = "fsmrac(leakage=sigma)", "fsmrac(leakage=gamma_sigma)"


def wing_rock(reading: str) -> str:
    """The wing-rock reading (``"p"`` or ``"phi"``) of a gust-shape table's row."""
    return "phi" if reading == PHI else "p"


# -- finding runs among sweep rows ------------------------------------------
def normalise(row: dict) -> dict:
    """Short keys of a sweep row's grid point: the command and noise by kind / mode,
    the controller by its label, numbers and strings as written."""
    out = {}
    for key, value in row["point"].items():
        if key == "command":
            out[key] = "step" if value.get("kind") == "step_sequence" else value.get("kind")
        elif key == "noise":
            out[key] = "off" if value.get("kind") == "none" else value.get("mode", "per_sample")
        elif key == "controller":
            out[key] = row["labels"][key]
        else:
            out[key] = value
    return out


def keyed(rows: list[dict], *axes: str) -> dict:
    """``{(value of each axis..., seed): row}`` with the values of :func:`normalise`."""
    return {tuple(normalise(r).get(a) for a in axes) + (r["seed"],): r for r in rows}


def is_ok(row) -> bool:
    return row is not None and row["status"] == "ok"


def trace(row) -> tuple[np.ndarray, np.ndarray]:
    """(time s, roll angle deg) of a run file."""
    with h5py.File(row["file"], "r") as f:
        return f["signals/time"][()], f["signals/roll_angle"][()] * DEG


def max_difference(a, b, window=None) -> float:
    """Largest |roll-angle difference| (deg) of two runs over ``window`` (s) or the whole run."""
    (t, x), (_, y) = trace(a), trace(b)
    n = min(len(x), len(y))
    keep = np.ones(n, bool) if window is None else (t[:n] >= window[0]) & (t[:n] <= window[1])
    return float(np.max(np.abs(x[:n] - y[:n])[keep]))


def tag(rows: list[dict], wing_rock: str, shape: Optional[str] = None) -> list[dict]:
    """Mark rows with their wing-rock reading (and, for the one-at-a-time cubic-on-phi rows,
    the reading name in the gust-shape slot, so that they are one more row of each table)."""
    for r in rows:
        r["point"] = {**r["point"], "wing_rock": wing_rock}
        if shape is not None:
            r["point"]["disturbance.shape"] = shape
    return rows


@dataclass
class Shared:
    """What several chapters read: the single runs and the seeded readings sweeps."""

    rows: dict[str, dict]        # single scenario -> summary row
    runs: dict[str, dict]        # single scenario -> run read back (storage.read_result)
    challenge: list[dict]        # readings_challenge (+ readings_wing_rock) rows
    no_gust: list[dict]          # readings_no_gust (+ readings_wing_rock_no_gust) rows
    study: list[dict]            # gust_spectrum rows
    readings: tuple[str, ...]    # the rows of a gust-shape table
    axis: str                    # what those rows vary
    seeds: list[int]
    phi: bool                    # the cubic-on-phi reading is available


class Jobs:
    """Runs the runs of one report into ``out/data``; ``ran`` / ``reused`` count the sweep runs
    simulated now / found complete from an earlier invocation."""

    def __init__(self, out: Path, quick: bool, workers: Optional[int], log: Callable[[str], None]):
        self.out, self.quick, self.workers, self.log = out, quick, workers, log
        self.data = out / "data"
        self.ran = self.reused = 0
        # the shipped scenarios: ./configs when run from a checkout, else beside the package (editable install)
        local = Path("configs")
        self.configs = local if (local / "challenge.yaml").exists() else ROOT / "configs"

    def img(self, name: str) -> Path:
        return self.out / name

    def scenario(self, name: str, overrides=None):
        return load_scenario(self.configs / name, overrides)

    def single_runs(self, phi: bool) -> dict[str, dict]:
        jobs = []
        for name in SINGLE:
            scenario = load_scenario(self.configs / f"{name}.yaml", ["output.plots=false"])
            jobs.append((name, scenario.to_dict(), str(self.data / "runs" / f"{name}.h5")))
        sine_as_written = load_scenario(self.configs / "fsmrac_challenge_sine.yaml",
                                        ["output.plots=false", "controller.leakage=gamma_sigma",
                                         "name=fsmrac_challenge_sine_as_written"])
        jobs.append(("fsmrac_challenge_sine_as_written", sine_as_written.to_dict(),
                     str(self.data / "runs" / "fsmrac_challenge_sine_as_written.h5")))
        if phi:  # the MFC's wing-rock runs under the cubic-on-phi reading (plant replaced whole: see the sweep file)
            for name in WING_ROCK_MFC:
                scenario = load_scenario(self.configs / f"{name}.yaml", ["output.plots=false", "plant=null",
                                         f"plant={{kind: delta_wing_roll, preset: {PHI_PRESET}}}", f"name={name}_cubic_phi"])
                jobs.append((f"{name}_cubic_phi", scenario.to_dict(), str(self.data / "runs" / f"{name}_cubic_phi.h5")))
        no_noise = load_scenario(self.configs / "mrac_wingrock_noise_step.yaml",
                                 ["output.plots=false", "noise={kind: none}", "name=mrac_wingrock_step"])
        jobs.append(("mrac_wingrock_step", no_noise.to_dict(), str(self.data / "runs" / "mrac_wingrock_step.h5")))
        check_writable(self.data / "runs")
        self.log(f"running {len(jobs)} single scenarios")
        return execute(jobs, "reproduce", workers=self.workers)

    def sweep(self, file: str, grid=None, extra=None, seeds: Optional[str] = None, plots: bool = True):
        spec = load_sweep(self.configs / "sweeps" / file, grid, seeds, extra, self.data / Path(file).stem)
        self.log(f"sweep {file}: {len(spec.runs)} runs")
        outcome = run_sweep(spec, workers=self.workers, plots=plots)
        self.ran += outcome.ran
        self.reused += outcome.skipped
        return spec, outcome

    def seeded(self, file: str, full: int, quick_grid=None) -> list[dict]:
        """Rows of a seeded readings sweep: ``full`` seeds, or (--quick) 2 seeds, ``quick_grid`` and 25 s runs."""
        seeds = "0:2" if self.quick else f"0:{full}"
        _, outcome = self.sweep(file, quick_grid if self.quick else None, ["duration=25"] if self.quick else None,
                                seeds=seeds, plots=False)
        return outcome.rows

    def gather(self) -> Shared:
        """The single runs and the seeded readings sweeps every comparison reads (the report's first runs)."""
        check_writable(self.out)
        phi = PHI_PRESET in PRESETS and (self.configs / "sweeps" / "readings_wing_rock.yaml").exists()
        rows = self.single_runs(phi)
        runs = {name: read_result(Path(row["file"])) for name, row in rows.items()}
        challenge = tag(self.seeded("readings_challenge.yaml", COMPARE_SEEDS), wing_rock="p")
        no_gust = tag(self.seeded("readings_no_gust.yaml", COMPARE_SEEDS), wing_rock="p")
        readings = SHAPES
        if phi:
            challenge += tag(self.seeded("readings_wing_rock.yaml", COMPARE_SEEDS), wing_rock="phi", shape=PHI)
            no_gust += tag(self.seeded("readings_wing_rock_no_gust.yaml", COMPARE_SEEDS), wing_rock="phi")
            readings = SHAPES + (PHI,)
        axis = "gust shape or wing-rock reading" if phi else "gust shape"
        study = self.seeded("gust_spectrum.yaml", STUDY_SEEDS, ["disturbance.corner=1,3,10"])
        seeds = sorted({r["seed"] for r in challenge})
        return Shared(rows, runs, challenge, no_gust, study, readings, axis, seeds, phi)
