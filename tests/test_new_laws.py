"""The laws of issue 17, each what it claims: a reduction to an existing law bit for bit where
its parameters make it one, and the compiled rule against the NumPy reference of
tests/reference_laws.py replayed on the record (every plant step a sample)."""

import numpy as np
import pytest

from fsmrac_cli.simulation import simulate

from conftest import make
from reference_laws import ocm_coefficient, ocm_step
from test_laws import STATE, _every_sample, _replay, _state_basis, _traces_equal


@pytest.fixture(scope="module")
def plain():
    return simulate(make(duration=3.0, controller={"kind": "mrac"}))


@pytest.mark.parametrize("controller", [
    {**STATE, "update": {"kind": "optimal_modification", "nu": 0.0}},
], ids=["ocm-nu0"])
def test_reductions_give_the_plain_trace_exactly(plain, controller):
    _traces_equal(simulate(make(duration=3.0, controller=controller)), plain)


def test_ocm_coefficient_is_negative_and_from_the_design():
    result, *_ = _every_sample({**STATE, "update": {"kind": "optimal_modification", "nu": 0.5}}, duration=0.01)
    c = result.design["ocm_coefficient_BPAinvB"]
    assert c == pytest.approx(ocm_coefficient(result.design["Ar"], result.design["P"]), rel=1e-12)
    assert c < 0


@pytest.mark.parametrize("nominal", [{"kind": "ackermann"}, {"kind": "pd_inversion", "Kp": 1.5, "Kd": 1.3}])
def test_ocm_against_reference(nominal):
    nu, gamma = 2.0, 200.0
    result, sig, s, _ = _every_sample({**STATE, "gamma": gamma, "nominal": nominal,
                                       "update": {"kind": "optimal_modification", "nu": nu}})
    a = result.design.get("error_dynamics_A", result.design["Ar"])
    c = ocm_coefficient(a, result.design["P"])
    worst = _replay(result, _state_basis(sig), lambda k, w, b: ocm_step(w, b, s[k], gamma, nu, c, 1e-3))
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    assert np.max(np.abs(result.weights)) > 1e-3
