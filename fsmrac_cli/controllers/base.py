"""What every controller hands the kernel, and the adaptive-law discretisation.

Every law has the form (sampled every ``sample_time``, held in between)::

    uc = -k_plant . [p_m, phi_m, u, u'] - k_ref . z + k_int * S + k_cmd * r - uad

``z`` is the reference model state with ``∫ phi_r dt`` appended, advanced by
its exact zero-order-hold discretisation at every plant step with ``r`` held
(identical to advancing it at the sample time, and it gives the reference
between samples for the metrics); ``S = sum_j phi_m,j * dt`` is the
controller's integral of the measured roll angle (forward rectangle rule, the
measurement being known only at samples). ``uad = W' beta``.

Weight updates (4.29) ``W' = -lambda W + gamma beta s`` with ``s = e' P B`` and
``e = [p_m, phi_m] - [p_r, phi_r]`` are discretised exactly for the linear
leakage with ``beta s`` held over the sample::

    W+ = a W + c beta s,   a = exp(-lambda dt),   c = gamma (1 - a) / lambda  (c = gamma dt if lambda = 0)

``lambda = gamma sigma`` for ``leakage: gamma_sigma`` (4.29 as written) and
``lambda = sigma`` for ``leakage: sigma``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..plant import ActuatorModel
from ..registry import Registry

BASIS_NONE, BASIS_STATE, BASIS_FOURIER = 0, 1, 2


@dataclass(frozen=True)
class DesignContext:
    """What a controller design may read from the scenario besides its own section."""

    actuator: ActuatorModel
    reference_omega: float
    reference_zeta: float
    sample_time: float
    plant_step: float


@dataclass(frozen=True)
class ControllerLaw:
    """Kernel-ready controller: gains, discretised reference model, adaptive law."""

    kind: str
    ref_A: np.ndarray
    ref_B: np.ndarray
    k_plant: np.ndarray
    k_ref: np.ndarray
    k_int: float
    k_cmd: float
    basis: int = BASIS_NONE
    basis_labels: tuple[str, ...] = ()
    leak_a: float = 1.0
    leak_c: float = 0.0
    pb: np.ndarray = field(default_factory=lambda: np.zeros(2))
    omega0: float = 0.0
    n_harmonics: int = 0
    report: dict[str, Any] = field(default_factory=dict)

    @property
    def n_basis(self) -> int:
        return len(self.basis_labels)

    @property
    def adaptive(self) -> bool:
        return self.basis != BASIS_NONE


def leakage_coefficients(gamma: float, sigma: float, leakage: str, sample_time: float) -> tuple[float, float]:
    """``(a, c)`` of the exact update above for ``Gamma = gamma I``."""
    rate = gamma * sigma if leakage == "gamma_sigma" else sigma
    a = math.exp(-rate * sample_time)
    c = gamma * (1.0 - a) / rate if rate > 0.0 else gamma * sample_time
    return a, c


def matrix_report(**arrays) -> dict[str, Any]:
    """Design numbers as nested lists for JSON and tables."""
    return {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in arrays.items()}


CONTROLLERS: Registry[ControllerLaw] = Registry("controller")
