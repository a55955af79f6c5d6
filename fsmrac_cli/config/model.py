"""The scenario model: typed, frozen sections validated once at load time. SI units; a
field in degrees says so in its name."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, Optional

import yaml
from pydantic import Field, field_validator, model_validator

from ..errors import short
from ..schema import ComponentConfig, Section
from ..simulation.delay import DelayConfig, check_delays

#: libyaml's emitter when present (10x faster than the pure-Python one; same output).
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


class ReferenceConfig(Section):
    """Desired rigid-body dynamics (2.10): natural frequency (rad/s) and damping."""

    omega: float = Field(0.4, gt=0, description="rad/s, natural frequency", json_schema_extra={"symbol": "ω_r"})
    zeta: float = Field(0.707, gt=0, description="damping ratio", json_schema_extra={"units": "1", "symbol": "ζ_r"})
    initial: Literal["rest", "plant"] = Field(
        "rest", description="where the reference model starts: at rest, or at the plant's initial state "
                            "(the published codes' choice)")


class OutputConfig(Section):
    """Where and what to write. ``dir`` defaults to ``results/<name>``."""

    dir: Optional[str] = None
    plots: bool = True
    decimate: int = Field(10, ge=1, description="store every k-th plant step; metrics use every step")
    traces: Literal["all", "none"] = Field("all", description="none: store metrics and status only")

    @field_validator("dir")
    @classmethod
    def _path(cls, value):
        if value is None:
            return value
        if "\0" in value or not value.strip():
            raise ValueError("output.dir: must be a directory name (no NUL byte, not empty); fix: e.g. results/try")
        if len(value.encode()) > 1024 or any(len(part.encode()) > 255 for part in value.split("/")):
            raise ValueError(f"output.dir: {short(value)} is longer than the file system allows (1024 bytes, "
                             "255 per name); fix: use a shorter directory name")
        return value


class LimitsConfig(Section):
    """Resource guards (README, Bad input): ``memory_mb`` and ``steps`` are checked before a run
    starts and bound what it may allocate; ``seconds`` bounds its wall time while it runs (a run
    that takes longer stops, nothing is written; a sweep records it as failed). Raise them with
    ``--set``."""

    memory_mb: float = Field(2048.0, gt=0, description="MiB a run may hold: traces, tabulated signals, delay lines")
    steps: int = Field(10**9, ge=1, description="plant steps of one run")
    seconds: Optional[float] = Field(None, gt=0, description="s of wall time a run may take (absent: no limit)")


class SimulationConfig(Section):
    """The integrator of the continuous states, and divergence detection, after every plant step:
    the run stops (status ``diverged``) when a state or the weights leave these bounds or are not
    finite. The defaults are far outside every shipped scenario that stays ok (they reach 7.5 deg,
    5 deg/s, 21 deg, |W| 53)."""

    max_roll_angle_deg: float = Field(180.0, gt=0)
    max_roll_rate_deg_s: float = Field(1000.0, gt=0)
    max_aileron_deg: float = Field(90.0, gt=0, description="actuated aileron; beyond any real surface")
    max_weight_norm: float = Field(1.0e4, gt=0, description="|W| of an adaptive law")
    integrator: Literal["rk4", "euler"] = Field(
        "rk4", description="plant + actuator integration at plant_step: classic RK4 (the thesis), or "
                           "explicit Euler x+ = x + h f(x, t) as published codes integrate")
    fused_multiply_add: bool = Field(
        True, description="true: a*b + c may round once where the compiler fuses it (the shipped traces); "
                          "false: every product and sum rounds on its own, so that a batch runs on SIMD lanes "
                          "(8 runs per instruction stream), bit-identical to each run alone")


class Bound(Section):
    """``{min: a, max: b}``: either may be left out."""

    min: Optional[float] = None
    max: Optional[float] = None

    def holds(self, value: float) -> bool:
        if value is None or value != value:  # NaN never satisfies a bound
            return False
        return (self.min is None or value >= self.min) and (self.max is None or value <= self.max)

    def text(self) -> str:
        parts = ([f">= {self.min:g}"] if self.min is not None else []) + ([f"<= {self.max:g}"] if self.max is not None else [])
        return " and ".join(parts) or "any"


class Expectations(Section):
    """What ``fsmrac batch`` checks after the run (CI gates)."""

    status: Optional[Literal["ok", "diverged"]] = None
    diverged_at: Optional[Bound] = None
    rms_error_deg: Optional[Bound] = None
    max_error_deg: Optional[Bound] = None
    rms_aileron_deg: Optional[Bound] = None
    rms_estimation_error: Optional[Bound] = None
    final_weight_norm: Optional[Bound] = None

    def failures(self, status: str, diverged_at, metrics: dict) -> list[str]:
        """Each expectation that does not hold, as one line."""
        out = []
        if self.status is not None and status != self.status:
            out.append(f"status is {status}, expected {self.status}")
        if self.diverged_at is not None and not self.diverged_at.holds(diverged_at):
            out.append(f"diverged_at = {diverged_at}, expected {self.diverged_at.text()}")
        for name in ("rms_error_deg", "max_error_deg", "rms_aileron_deg", "rms_estimation_error", "final_weight_norm"):
            bound = getattr(self, name)
            if bound is not None and not bound.holds(metrics.get(name)):
                out.append(f"{name} = {metrics.get(name):.6g}, expected {bound.text()}")
        return out


class Scenario(Section):
    """One resolved scenario. SI units; a field in degrees says so in its name."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.\-]+$", max_length=100)
    description: str = ""
    duration: float = Field(50.0, gt=0, description="s")
    plant_step: float = Field(1.0e-4, gt=0, description="s, fixed RK4 step")
    sample_time: float = Field(1.0e-4, gt=0, description="s, controller period")
    plant: ComponentConfig
    actuator: ComponentConfig
    command: ComponentConfig
    disturbance: ComponentConfig
    noise: ComponentConfig
    reference: ReferenceConfig = ReferenceConfig()
    controller: ComponentConfig
    output: OutputConfig = OutputConfig()
    simulation: SimulationConfig = SimulationConfig()
    delay: DelayConfig = DelayConfig()
    expect: Optional[Expectations] = None
    limits: LimitsConfig = LimitsConfig()

    @model_validator(mode="after")
    def _steps(self):
        """Step relations, in float arithmetic that cannot overflow."""
        h = self.plant_step
        steps = self.duration / h
        if not steps <= self.limits.steps:
            raise ValueError(
                f"duration: {self.duration:g} s at plant_step {h:g} s is {steps:.3g} plant steps, more than "
                f"limits.steps ({self.limits.steps:g}); fix: shorten duration, raise plant_step, or raise the limit "
                f"with --set limits.steps=N"
            )
        if steps < 1.0 - 1e-9:
            raise ValueError(
                f"duration: {self.duration:g} s is shorter than one plant_step ({h:g} s); fix: use e.g. {h:g} or more"
            )
        if abs(steps - round(steps)) > 1e-9 * steps:
            raise ValueError(
                f"duration: must be an integer multiple of plant_step ({h:g} s), got "
                f"{self.duration:g} s; fix: use e.g. {max(1, round(steps)) * h:g}"
            )
        ratio = self.sample_time / h
        if ratio > steps * (1.0 + 1e-9):
            raise ValueError(
                f"sample_time: {self.sample_time:g} s is longer than the run ({self.duration:g} s): the controller "
                f"would act once; fix: use a sample_time of at most duration, e.g. {h:g}"
            )
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(
                f"sample_time: must be an integer multiple of plant_step ({h:g} s), got "
                f"{self.sample_time:g} s; fix: use e.g. {max(1, round(ratio)) * h:g}"
            )
        nyquist = math.pi / self.sample_time
        omega, zeta = self.reference.omega, self.reference.zeta
        fastest = omega * (zeta + math.sqrt(zeta * zeta - 1.0) if zeta > 1.0 else 1.0)  # rad/s, poles of (2.10)
        if not (omega >= 1e-6 and fastest < nyquist):
            raise ValueError(
                f"reference.omega, reference.zeta: the reference poles ({omega:g} rad/s, damping {zeta:g}; fastest "
                f"{fastest:.4g} rad/s) must lie in [1e-06, pi / sample_time = {nyquist:.4g}) rad/s for a sampled "
                "reference model to mean something; fix: use e.g. omega 0.4, zeta 0.707"
            )
        check_delays(self.delay, self.plant_step, self.duration)
        return self

    # -- derived quantities -------------------------------------------------
    @property
    def steps_per_sample(self) -> int:
        return int(round(self.sample_time / self.plant_step))

    @property
    def n_steps(self) -> int:
        return int(round(self.duration / self.plant_step))

    @property
    def output_dir(self) -> Path:
        return Path(self.output.dir) if self.output.dir else Path("results") / self.name

    def to_dict(self) -> dict[str, Any]:
        return self.model_dump(mode="json", serialize_as_any=True)

    def to_yaml(self) -> str:
        return yaml.dump(self.to_dict(), Dumper=_DUMPER, sort_keys=False)

    def identity(self) -> str:
        """Hash of what determines the traces (not the name, output place or expectations)."""
        import hashlib
        import json

        data = self.to_dict()
        for key in ("name", "description", "expect", "limits"):
            data.pop(key, None)
        data["output"] = {"decimate": data["output"]["decimate"]}
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()

    def seeds(self) -> dict[str, int]:
        out = {}
        for section in ("disturbance", "noise"):
            seed = getattr(getattr(self, section), "seed", None)
            if seed is not None:
                out[f"{section}_seed"] = int(seed)
        return out
