"""Markdown tables: the one writer every report uses (REPRODUCTION.md, LAWS.md, MARGINS.md, ...).

A ground-floor utility: it imports nothing from the rest of the package.

>>> print(table(["law", "RMS error (deg)"], [["MRAC", 0.12345], ["L1", None]], align="lr", formats=[None, ".3g"]))
| law | RMS error (deg) |
|---|---:|
| MRAC | 0.123 |
| L1 | – |

Cells are written as given (``str(cell)``) unless their column has a format: then a number is written with
``format(number, spec)`` (or ``spec(number)`` for a callable) and a missing number (``None`` or NaN) as
``missing``. Text in a formatted column passes through unchanged, so a column may mix numbers and words
("diverged at 3.2 s").
"""

from __future__ import annotations

import math
import numbers
from typing import Callable, Iterable, Mapping, Sequence, Union

Format = Union[str, Callable[[float], str], None]

#: Alignment letter -> the rule cell under the header.
RULES = {"l": "---", "r": "---:", "c": ":---:"}
_WORDS = {"left": "l", "right": "r", "center": "c", "centre": "c"}


def _letters(align, columns: int) -> list[str]:
    if align is None:
        return ["l"] * columns
    letters = [_WORDS.get(a, a) for a in (list(align) if isinstance(align, str) else align)]
    if len(letters) != columns:
        raise ValueError(f"markdown table: align gives {len(letters)} columns ({align!r}), the header has {columns}")
    wrong = [a for a in letters if a not in RULES]
    if wrong:
        raise ValueError(f"markdown table: align {wrong[0]!r} is not one of l, r, c (left, right, center)")
    return letters


def _formats(formats, headers: Sequence[str]) -> list[Format]:
    if formats is None or isinstance(formats, str) or callable(formats):
        return [formats] * len(headers)
    if isinstance(formats, Mapping):
        unknown = [k for k in formats if not (k in headers or (isinstance(k, int) and 0 <= k < len(headers)))]
        if unknown:
            raise ValueError(f"markdown table: formats names column {unknown[0]!r}, not in the header {list(headers)}")
        return [formats.get(h, formats.get(i)) for i, h in enumerate(headers)]
    formats = list(formats)
    if len(formats) != len(headers):
        raise ValueError(f"markdown table: formats gives {len(formats)} columns, the header has {len(headers)}")
    return formats


def cell(value, spec: Format = None, missing: str = "–") -> str:
    """One cell's text: ``value`` formatted with ``spec`` when it is a number (see the module docstring)."""
    if spec is None:
        return str(value)
    if value is None or (isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isnan(value)):
        return missing
    if isinstance(value, numbers.Number) and not isinstance(value, bool):
        return spec(value) if callable(spec) else format(value, spec)
    return str(value)


def table_lines(headers: Sequence[str], rows: Iterable[Sequence], align: Union[str, Sequence[str], None] = None,
                formats: Union[Format, Sequence[Format], Mapping, None] = None, missing: str = "–",
                escape: bool = True) -> list[str]:
    """The table as lines: header, rule, one line per row.

    ``align``: one letter per column (``"lrr"``; l = left, r = right, c = center) or words
    (``["left", "right"]``); none = every column left (a plain ``---`` rule). ``formats``: one format for every
    column (``".3g"``), one per column (``[None, ".3g", "d"]``, ``None`` = as given), or a mapping from header
    or column index to format. ``missing``: the text of ``None``/NaN in a formatted column. ``escape`` (default on): write
    ``|`` inside a cell as ``\\|`` so it does not split the cell.
    """
    headers = list(headers)
    if not headers:
        raise ValueError("markdown table: no columns (the header is empty)")
    letters = _letters(align, len(headers))
    specs = _formats(formats, headers)

    def line(cells: Sequence[str]) -> str:
        if escape:
            cells = [c.replace("|", "\\|") for c in cells]
        return "| " + " | ".join(cells) + " |"

    out = [line([str(h) for h in headers]), "|" + "|".join(RULES[a] for a in letters) + "|"]
    for i, row in enumerate(rows):
        row = list(row)
        if len(row) != len(headers):
            raise ValueError(f"markdown table: row {i} has {len(row)} cells, the header has {len(headers)}: {row!r}")
        out.append(line([cell(value, spec, missing) for value, spec in zip(row, specs)]))
    return out


def table(headers: Sequence[str], rows: Iterable[Sequence], align: Union[str, Sequence[str], None] = None,
          formats: Union[Format, Sequence[Format], Mapping, None] = None, missing: str = "–",
          escape: bool = True) -> str:
    """The table as one string, lines joined by newlines, no newline at the end (see :func:`table_lines`)."""
    return "\n".join(table_lines(headers, rows, align, formats, missing, escape))


def records(rows: Iterable[Mapping], columns: Mapping[str, str], **options) -> str:
    """A table from dict rows: ``columns`` maps a header to the key of each row it shows
    (``{"RMS error (deg)": "rms_error_deg"}``); ``options`` as for :func:`table`."""
    keys = list(columns.values())
    return table(list(columns), ([row[k] for k in keys] for row in rows), **options)


__all__ = ["RULES", "cell", "records", "table", "table_lines"]
