"""Scenario files: typed, frozen, validated once at load time.

``load_scenario(path, overrides)`` reads YAML, resolves ``extends:`` chains
(paths relative to the including file; a component section whose ``kind``
changes replaces the inherited one instead of merging), applies ``--set``
overrides (values parsed as YAML), looks every component ``kind`` up in its
registry and validates the whole. Every failure is a :class:`ConfigError` whose
text names the file, the field path, the value and the fix.

- :mod:`.model` the sections and :class:`Scenario`;
- :mod:`.reading` safe YAML reading (size, depth, aliases, encodings);
- :mod:`.overrides` ``extends:`` chains and ``--set`` overrides;
- :mod:`.messages` validation errors as messages;
- :mod:`.load` validation, then the checks before a run (:mod:`fsmrac_cli.running.preflight`).
"""

from ..components import COMPONENTS
from ..errors import MAX_SHOWN, short
from ..running.design import design_law
from ..running.preflight import footprint, preflight, size_text
from .load import load_scenario, scenario_from_dict, validate_scenario
from .model import Bound, Expectations, LimitsConfig, OutputConfig, ReferenceConfig, Scenario, SimulationConfig
from .overrides import apply_overrides, apply_pairs, merge, parse_override, read_resolved, unset_overrides
from .reading import MAX_DEPTH, MAX_EXTENDS, MAX_FILE_BYTES, MAX_VALUES, decode, parse_yaml, read_text, read_yaml

__all__ = [
    "COMPONENTS", "MAX_DEPTH", "MAX_EXTENDS", "MAX_FILE_BYTES", "MAX_SHOWN", "MAX_VALUES", "Bound", "Expectations",
    "LimitsConfig", "OutputConfig", "ReferenceConfig", "Scenario", "SimulationConfig", "apply_overrides",
    "apply_pairs", "decode", "design_law", "footprint", "load_scenario", "merge", "parse_override", "parse_yaml",
    "preflight", "read_resolved", "read_text", "read_yaml", "scenario_from_dict", "short", "size_text",
    "unset_overrides", "validate_scenario",
]
