"""The RBF basis (its NumPy form and YAML keys) and the approximation study of the wing-rock term."""

import numpy as np
import pytest
from pydantic import ValidationError

from fsmrac_cli.analysis.approximation import BOXES, approximation_markdown, approximation_table, fit_wing_rock, rbf_layout
from fsmrac_cli.controllers.rbf import RbfBasisConfig, rbf_features


def test_gaussian_width_is_the_standard_deviation():
    centres = np.array([[0.1, -0.2]])
    at_centre = rbf_features(0.1, -0.2, centres, (0.5, 2.0), bias=False)
    one_width_phi = rbf_features(0.6, -0.2, centres, (0.5, 2.0), bias=False)
    one_width_p = rbf_features(0.1, 1.8, centres, (0.5, 2.0), bias=False)
    np.testing.assert_allclose([at_centre[0], one_width_phi[0], one_width_p[0]], [1.0, np.exp(-0.5), np.exp(-0.5)],
                               rtol=1e-15)


def test_bias_comes_first_and_shapes_follow_the_inputs():
    centres = np.zeros((3, 2))
    out = rbf_features(np.zeros((4, 5)), np.zeros((4, 5)), centres, (1.0, 1.0), bias=True)
    assert out.shape == (4, 5, 4)
    assert np.all(out[..., 0] == 1.0)


def test_grid_config_gives_phi_slowest_centres_and_labels():
    config = RbfBasisConfig(grid={"phi": [-2, 2, 3], "p": [-1, 1, 2]}, width=[1.0, 0.5], bias=True)
    np.testing.assert_array_equal(config.centre_array(), [[-2, -1], [-2, 1], [0, -1], [0, 1], [2, -1], [2, 1]])
    assert config.width_pair() == (1.0, 0.5)
    assert config.labels()[:2] == ("1", "rbf(-2,-1)")


@pytest.mark.parametrize("raw, text", [
    ({"width": 1.0}, "give exactly one of grid and centres"),
    ({"grid": {"phi": [-2, 2, 5], "p": [-2, 2, 5]}, "centres": [[0, 0]]}, "give exactly one of grid and centres"),
    ({"centres": [[0, 0]], "width": 0.0}, "widths must be > 0"),
    ({"grid": {"phi": [2, -2, 5], "p": [-2, 2, 5]}}, "high must be > low"),
    ({"grid": {"phi": [-2, 2, 0], "p": [-2, 2, 5]}}, "at least one centre"),
])
def test_bad_rbf_sections_are_named(raw, text):
    with pytest.raises(ValidationError, match=text):
        RbfBasisConfig(**raw)


def test_fit_is_exact_for_a_function_in_the_span():
    """The least-squares machinery: a target made of the basis itself is recovered."""
    box = BOXES[0]
    centres, widths = rbf_layout(box, 4)
    phi, p = np.meshgrid(np.linspace(-0.2, 0.2, 41), np.linspace(-0.1, 0.1, 41), indexing="ij")
    features = rbf_features(phi.ravel(), p.ravel(), centres, widths, True)
    weights = np.linspace(-1, 1, features.shape[1])
    recovered, *_ = np.linalg.lstsq(features, features @ weights, rcond=None)
    np.testing.assert_allclose(recovered, weights, atol=1e-8)


def test_approximation_table_reference_values():
    """Reference numbers of the table in LAWS.md / README (thesis wing rock (2.4), bias on, width = spacing)."""
    rows = {(r["box"], r["centres"]): r for r in approximation_table()}
    assert rows[("operating", 100)]["relative_rms"] == pytest.approx(0.0200, abs=5e-4)
    assert rows[("operating", 4)]["relative_rms"] == pytest.approx(0.0390, abs=5e-4)
    assert rows[("literature", 100)]["relative_rms"] == pytest.approx(0.0218, abs=5e-4)
    # more centres never make the 10 x 10 fit worse than the 2 x 2 one, in either box
    for box in ("operating", "literature"):
        assert rows[(box, 100)]["rms_error"] < rows[(box, 4)]["rms_error"]
    table = approximation_markdown(list(rows.values()))
    assert table.count("\n") == len(rows) + 1 and "| operating | 100 | 101 |" in table


def test_wider_gaussians_fit_better_but_need_large_weights():
    narrow, wide = fit_wing_rock(BOXES[0], 5, 0.5), fit_wing_rock(BOXES[0], 5, 2.0)
    assert wide["relative_rms"] < narrow["relative_rms"] / 4
    assert wide["weight_norm"] > 50 * narrow["weight_norm"]
