"""Published set-ups: the pulse command, the literature presets and configs/literature/."""

import numpy as np
import pytest

from fsmrac_cli.config import load_scenario
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.plant.presets import PRESETS
from fsmrac_cli.signals import COMMANDS
from fsmrac_cli.running import simulate

from conftest import CONFIGS, make


def test_pulses_are_half_open_intervals_in_degrees():
    scenario = make(command={"kind": "pulses", "pulses": [{"start": 15, "duration": 2, "value_deg": 90.0},
                                                          {"start": 25, "duration": 2, "value_deg": -45.0}]})
    command = COMMANDS.get("pulses").build(scenario.command)
    t = np.array([0.0, 14.999, 15.0, 16.999, 17.0, 25.0, 26.999, 27.0])
    np.testing.assert_array_equal(command.sample(t), np.radians([0, 0, 90, 90, 0, -45, -45, 0]))


def test_a_pulse_needs_a_positive_duration():
    with pytest.raises(ConfigError, match=r"command.pulses\[0\].duration: input should be greater than 0"):
        make(command={"kind": "pulses", "pulses": [{"start": 1, "duration": 0, "value_deg": 1}]})


LITERATURE = sorted((CONFIGS / "literature").glob("*.yaml"))


def test_there_are_the_three_published_set_ups():
    assert [p.stem for p in LITERATURE] == ["composite_mrac_2018", "concurrent_learning_2011", "gp_mrac_rbf_2015"]


@pytest.mark.parametrize("path", LITERATURE, ids=[p.stem for p in LITERATURE])
def test_literature_set_ups_say_what_differs_and_run(path):
    text = path.read_text()
    assert "# Same:" in text and "# Differs:" in text
    scenario = load_scenario(path, ["duration=2.0", "output.plots=false"])
    assert scenario.plant.preset in PRESETS
    assert simulate(scenario).status == "ok"


def test_presets_carry_their_sources_and_the_literature_values():
    for name in ("chowdhary_johnson", "elzebda_nayfeh_mook_25", "elzebda_nayfeh_mook_25_cho", "tarn_hsu_25"):
        assert "LITERATURE.md" in PRESETS[name].source
    tarn = PRESETS["tarn_hsu_25"]
    a, c1, c2 = [-0.05686, 0.03254, 0.07334, -0.35970, 1.46810], 0.354, 0.001
    assert tarn.terms == ("phi", "p", "phi^2 p", "phi p^2", "phi^3")
    np.testing.assert_allclose(tarn.weights, [c1 * a[0], c1 * a[1] - c2, c1 * a[3], c1 * a[4], c1 * a[2]], rtol=1e-15)
    assert "unconfirmed" in tarn.note and tarn.input_limit == 1.75
    cho = PRESETS["elzebda_nayfeh_mook_25_cho"]
    np.testing.assert_allclose(np.array(cho.weights) * 1e-3, PRESETS["elzebda_nayfeh_mook_25"].weights, rtol=1e-15)
    cj = PRESETS["chowdhary_johnson"]
    assert cj.terms[0] == "1" and cj.weights[0] == 0.8 and cj.control_effectiveness == 1.0
