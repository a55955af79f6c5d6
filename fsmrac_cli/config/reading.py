"""Reading scenario files safely: bounded size, depth and alias expansion, no duplicate keys,
no tags, UTF-8 only; every failure a :class:`~fsmrac_cli.errors.ConfigError` naming the file."""

from __future__ import annotations

import codecs
import errno
import os
import re
import stat
from pathlib import Path
from typing import Any, Optional

import yaml

from ..errors import MAX_SHOWN, ConfigError, short, shown_path

#: Limits on what is read (README, Bad input). Scenario files are small: these
#: are far above any real one and far below what would hurt the machine.
MAX_FILE_BYTES = 1 << 20          # one file
MAX_DEPTH = 32                    # nesting of mappings and lists
MAX_VALUES = 100_000              # values in a document, aliases expanded
MAX_EXTENDS = 16                  # files in one extends: chain


_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_BaseLoader):
    """Safe loader that rejects duplicate keys and reads ``1e-4`` as a number (YAML 1.2)."""

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                ident = (key_node.tag, key_node.value)
                if ident in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {short(key_node.value)} (first at line {seen[ident].line + 1})",
                        key_node.start_mark)
                seen[ident] = key_node.start_mark
        return super().construct_mapping(node, deep)


# YAML 1.2 booleans: only true / false. YAML 1.1 also reads on/off/yes/no as booleans, which
# turned the key ``on:`` of the update rules (e-modification, dead zone) and basis parts into True.
_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in _BaseLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _check_expansion(root, where: str) -> None:
    """Bound depth and size with aliases expanded (billion laughs), and reject cycles."""
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    on_path: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            on_path.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(size[id(k)] for k in kids)
            height[key] = 1 + max((height[id(k)] for k in kids), default=0)
            if size[key] > MAX_VALUES:
                raise ConfigError(
                    f"{where}: line {node.start_mark.line + 1}: more than {MAX_VALUES} values once aliases are "
                    "expanded (a YAML alias bomb, or a huge list). Fix: a scenario has a few dozen values; remove "
                    "the aliases or the long list.")
            if height[key] > MAX_DEPTH:
                raise ConfigError(
                    f"{where}: line {node.start_mark.line + 1}: nested deeper than {MAX_DEPTH} levels "
                    "(aliases expanded). Fix: flatten the structure; scenario files nest 3 levels.")
            continue
        if key in size:
            continue
        if key in on_path:
            raise ConfigError(f"{where}: line {node.start_mark.line + 1}: an alias refers to itself (a recursive "
                              "structure). Fix: remove the alias.")
        on_path.add(key)
        stack.append((node, True))
        stack.extend((k, False) for k in _children(node) if id(k) not in size)


def parse_yaml(text: str, where: str) -> Any:
    """YAML text -> Python data, with bounded depth and alias expansion and no duplicate keys."""
    try:
        depth = 0
        for event in yaml.parse(text, Loader=_BaseLoader):
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise ConfigError(
                        f"{where}: line {event.start_mark.line + 1}: nested deeper than {MAX_DEPTH} levels. "
                        "Fix: flatten the structure; scenario files nest 3 levels.")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _check_expansion(node, where)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except ConfigError:
        raise
    except (ValueError, OverflowError) as exc:  # e.g. a whole number of more than 4300 digits
        raise ConfigError(f"{where}: a value cannot be read ({short(str(exc))[1:-1]}). Fix: write a number that "
                          "fits in 64 bits (e.g. 1e300 for a large float).") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        if mark is None and getattr(exc, "position", None) is not None:  # a reader error
            line = text.count("\n", 0, exc.position) + 1
            column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
            where_text = f"line {line}, column {column}: "
        else:
            where_text = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        character = getattr(exc, "character", None)
        if character is not None and getattr(exc, "position", None) is not None:
            code = character if isinstance(character, int) else ord(character[:1] or "\0")
            problem = f"character {code:#x} is not allowed in YAML"
        if "nesting depth" in problem and mark is not None:  # libyaml's own limit, reached while scanning
            raise ConfigError(f"{where}: line {mark.line + 1}: nested deeper than {MAX_DEPTH} levels. "
                              "Fix: flatten the structure; scenario files nest 3 levels.") from None
        if "tag" in problem and "constructor" in problem:
            problem += "; tags (!!python/..., !custom) are not accepted"
        raise ConfigError(
            f"{where}: {where_text}malformed YAML ({problem if len(problem) <= 3 * MAX_SHOWN else problem[:3 * MAX_SHOWN] + '...'}). "
            "Fix: correct the YAML syntax there (indentation, a missing ':', an unclosed bracket or quote, "
            "a duplicate key)."
        ) from None


def _kind_of(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def read_text(path: Path, top: Optional[Path] = None) -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_FILE_BYTES`; every failure a ConfigError."""
    top = top or path
    shown = shown_path(path)
    extended = "" if path == top else f" (extended from {top})"
    try:
        info = os.stat(path)
    except FileNotFoundError:
        dangling = os.path.islink(path)
        raise ConfigError(f"{shown}: {'a symbolic link to a missing file' if dangling else 'no such file'}{extended}. "
                          "Fix: check the path and the file name.") from None
    except (OSError, ValueError) as exc:
        reason = {errno.ELOOP: "a loop of symbolic links", errno.ENAMETOOLONG: "the name is too long",
                  errno.ENOTDIR: "a part of the path is not a directory"}.get(getattr(exc, "errno", None))
        reason = reason or ("the name contains a NUL byte" if isinstance(exc, ValueError) else exc.strerror)
        raise ConfigError(f"{shown}: cannot be read ({reason}){extended}. Fix: check the path.") from None
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(f"{shown}: is {_kind_of(info.st_mode)}, not a regular file{extended}. "
                          "Fix: pass a scenario YAML file.")
    if info.st_size > MAX_FILE_BYTES:
        raise ConfigError(f"{shown}: is {info.st_size} bytes, more than the {MAX_FILE_BYTES} bytes a scenario file "
                          f"may have{extended}. Fix: pass a scenario YAML file (they are a few hundred bytes).")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ConfigError(f"{shown}: cannot be read ({exc.strerror}){extended}. "
                          "Fix: check the path and its permissions.") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(f"{shown}: is more than {MAX_FILE_BYTES} bytes{extended}. Fix: pass a scenario YAML file.")
    return decode(data, shown + extended)


def decode(data: bytes, where: str) -> str:
    """UTF-8 bytes -> text; UTF-16/32 and Latin-1 get a message that says so."""
    fix = "Fix: save the file as UTF-8 (e.g. iconv -f {0} -t UTF-8 FILE > NEW)."
    for bom, name in ((codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
                      (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16")):
        if data.startswith(bom):
            raise ConfigError(f"{where}: is {name} encoded, not UTF-8. " + fix.format(name))
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):]
    nul = data.find(b"\x00")
    if nul >= 0:
        wide = data[:64].count(b"\x00") * 4 >= min(len(data), 64)
        line = data.count(b"\n", 0, nul) + 1
        raise ConfigError(f"{where}: " + ("looks UTF-16 or UTF-32 encoded (NUL bytes), not UTF-8. " + fix.format("UTF-16")
                                          if wide else f"line {line}: contains a NUL byte. Fix: remove it; a scenario "
                                          "file is text."))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ConfigError(
            f"{where}: line {line}, column {column}: byte {data[exc.start]:#04x} is not UTF-8 (the file looks "
            "Latin-1 or Windows-1252 encoded). " + fix.format("LATIN1")) from None


def read_yaml(path: Path, top: Path) -> dict:
    """The top-level mapping of one YAML file (``top``: the file whose ``extends:`` chain led here)."""
    text = read_text(path, top)
    where = shown_path(path) + ("" if path == top else f" (extended from {top})")
    data = parse_yaml(text, where)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{where}: the top level must be a mapping of keys to values, got {type(data).__name__}. "
            "Fix: write the scenario as 'key: value' lines (see docs/scenarios.md)."
        )
    return data
