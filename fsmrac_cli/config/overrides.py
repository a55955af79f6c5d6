"""``extends:`` chains and ``--set`` overrides: how a scenario file and its parents and the
command line become one raw mapping (before validation)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Optional

from ..components import COMPONENTS
from ..errors import ConfigError, short
from .reading import MAX_EXTENDS, parse_yaml, read_yaml


def merge(base: dict, child: dict) -> dict:
    """Deep-merge ``child`` into ``base``; a section whose ``kind`` changes is replaced whole."""
    out = copy.deepcopy(base)
    for key, value in child.items():
        old = out.get(key)
        if isinstance(old, dict) and isinstance(value, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            out[key] = merge(old, value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_resolved(path: Path, _top: Optional[Path] = None, _chain: tuple = ()) -> dict:
    """The raw mapping of ``path`` with its ``extends:`` chain merged in (at most
    :data:`MAX_EXTENDS` files)."""
    top = _top or path
    try:
        resolved = path.resolve()
    except (OSError, RuntimeError, ValueError):  # symlink loops, NUL bytes: read_text says which
        resolved = path
    if resolved in _chain:
        names = " -> ".join(str(p) for p in (*_chain, resolved))
        raise ConfigError(f"{top}: extends: circular chain {short(names)[1:-1]}. Fix: remove one of the extends lines.")
    if len(_chain) >= MAX_EXTENDS:
        raise ConfigError(f"{top}: extends: the chain is longer than {MAX_EXTENDS} files ({_chain[0]} -> "
                          f"{_chain[1] if len(_chain) > 1 else ''} -> ... -> {path}). Fix: flatten the chain.")
    data = read_yaml(path, top)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str) or not parent or "\0" in parent or len(parent) > 1024:
        raise ConfigError(f"{path}: extends: must be a file name, got {short(parent)}. Fix: write extends: base.yaml")
    base = read_resolved(path.parent / parent, top, (*_chain, resolved))
    for field in COMPONENTS:  # a file's choice among alternatives replaces the one it extends
        mine, theirs = data.get(field), base.get(field)
        if isinstance(mine, dict) and isinstance(theirs, dict) and mine.get("kind", theirs.get("kind")) == theirs.get("kind"):
            _drop_alternatives(theirs, field, list(mine))
    return merge(base, data)


def parse_override(text: str) -> tuple[list[str], Any]:
    """``"controller.gamma=0.5"`` -> (["controller", "gamma"], 0.5); the value is YAML.
    ``KEY=null`` (or ``KEY=``) gives ``None``: :func:`apply_pairs` removes the key."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {short(text)}: expected KEY=VALUE with a dotted key. Fix: e.g. --set controller.gamma=0.5")
    parts = [part.strip() for part in key.strip().split(".")]
    if not all(parts):
        raise ConfigError(f"--set {short(text)}: the key has an empty part. Fix: e.g. --set controller.gamma=0.5")
    value = parse_yaml(raw, f"--set {short(text)}") if raw.strip() else None
    return parts, value


def apply_overrides(data: dict, overrides: list[str], source: Path) -> dict:
    """Apply ``KEY=VALUE`` texts (``--set``)."""
    pairs = []
    for text in overrides:
        try:
            pairs.append((*parse_override(text), text))
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None
    return apply_pairs(data, pairs, source)


def unset_overrides(keys) -> list[str]:
    """``--unset KEY`` as the ``--set KEY=null`` that removes it."""
    for key in keys or []:
        if "=" in key or not key.strip():
            raise ConfigError(f"--unset {short(key)}: expected a dotted KEY without a value. "
                              "Fix: e.g. --unset plant.wing_rock")
    return [f"{key}=null" for key in keys or []]


def _remove(data: dict, path: list[str]) -> None:
    """Remove ``path`` (a missing key or section is nothing to remove)."""
    node = data
    for part in path[:-1]:
        node = node.get(part) if isinstance(node, dict) else None
        if not isinstance(node, dict):
            return
    node.pop(path[-1], None)


def _drop_alternatives(section: dict, field: str, keys) -> None:
    """Remove from ``section`` (the component section ``field``) the alternatives of ``keys``
    (:attr:`~fsmrac_cli.schema.ComponentConfig.alternatives`): the override's choice wins."""
    registry, default = COMPONENTS[field]
    kind = section.get("kind", (default or {}).get("kind"))
    if not isinstance(kind, str) or kind not in registry:
        return  # validation reports the kind
    for group in getattr(registry.get(kind).config_model, "alternatives", ()):
        if any(key in group for key in keys):
            for other in group:
                if other not in keys:
                    section.pop(other, None)


def _list_index(items: list, part: str, where: list, text: str, source: Path) -> int:
    """``part`` as an index of ``items`` (the list at ``where``), or the message naming the range."""
    if not part.isdigit() or int(part) >= len(items):
        name = ".".join(where)
        raise ConfigError(f"{source}: --set {short(text)[1:-1]}: {name} has {len(items)} entries, no entry {part}. "
                          f"Fix: an index from 0 to {len(items) - 1}, e.g. {name}.0")
    return int(part)


def apply_pairs(data: dict, pairs: list, source: Path) -> dict:
    """Apply ``(key path, value, label)`` triples; a dict value for a section merges
    into it unless its ``kind`` differs (then it replaces the section), and a key of a group of
    alternatives replaces the others (``plant.preset`` a file's ``plant.wing_rock``); ``None`` (``KEY=null``)
    removes the key before validation, so the field takes its default (a section: the
    default section, e.g. ``plant: {kind: delta_wing_roll}``)."""
    data = copy.deepcopy(data)
    for path, value, text in pairs:
        if value is None:
            _remove(data, path)
            continue
        node = data
        for i, part in enumerate(path[:-1]):
            if isinstance(node, list):   # an entry of a list of sections, e.g. controller.basis.0.width
                child = node[_list_index(node, part, path[:i], text, source)]
            else:
                child = node.get(part)
                if child is None:
                    child = node[part] = {}
            if isinstance(child, list) and path[i + 1].isdigit():
                node = child
                continue
            if not isinstance(child, dict):
                where = ".".join(path[: i + 1])
                raise ConfigError(
                    f"{source}: --set {short(text)[1:-1]}: {where} is {short(child)}, not a section. "
                    f"Fix: set {where} itself."
                )
            node = child
        leaf = path[-1]
        if isinstance(node, list):
            node[_list_index(node, leaf, path[:-1], text, source)] = copy.deepcopy(value)
            continue
        if len(path) == 2 and path[0] in COMPONENTS and node is data.get(path[0]):
            _drop_alternatives(node, path[0], [leaf])
        old = node.get(leaf)
        if isinstance(old, dict) and isinstance(value, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            if len(path) == 1 and leaf in COMPONENTS:
                _drop_alternatives(old, leaf, list(value))
            node[leaf] = merge(old, value)
        else:
            node[leaf] = copy.deepcopy(value)  # never alias the caller's value (sweep axes reuse it)
    return data
