"""Published set-ups: the pulse command, the literature presets and configs/literature/."""

import numpy as np
import pytest

from fsmrac_cli.errors import ConfigError
from fsmrac_cli.signals import COMMANDS

from conftest import make


def test_pulses_are_half_open_intervals_in_degrees():
    scenario = make(command={"kind": "pulses", "pulses": [{"start": 15, "duration": 2, "value_deg": 90.0},
                                                          {"start": 25, "duration": 2, "value_deg": -45.0}]})
    command = COMMANDS.get("pulses").build(scenario.command)
    t = np.array([0.0, 14.999, 15.0, 16.999, 17.0, 25.0, 26.999, 27.0])
    np.testing.assert_array_equal(command.sample(t), np.radians([0, 0, 90, 90, 0, -45, -45, 0]))


def test_a_pulse_needs_a_positive_duration():
    with pytest.raises(ConfigError, match=r"command.pulses\[0\].duration: input should be greater than 0"):
        make(command={"kind": "pulses", "pulses": [{"start": 1, "duration": 0, "value_deg": 1}]})
