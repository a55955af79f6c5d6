"""The one Markdown table writer (fsmrac_cli/markdown.py): exact output, alignment, number formats, errors."""

import math

import numpy as np
import pytest

from fsmrac_cli import markdown
from fsmrac_cli.markdown import cell, records, table, table_lines


def test_plain_table_left_aligned_cells_as_given():
    assert table(["figure", "verdict"], [["2.2", "**holds**"], [4.10, 3]]) == (
        "| figure | verdict |\n"
        "|---|---|\n"
        "| 2.2 | **holds** |\n"
        "| 4.1 | 3 |")


def test_alignment_letters_and_words_give_the_same_rule():
    expected = "| a | b | c |\n|---|---:|:---:|"
    assert table(["a", "b", "c"], [], align="lrc") == expected
    assert table(["a", "b", "c"], [], align=["left", "right", "center"]) == expected


def test_formats_per_column_numbers_only_missing_as_dash():
    lines = table_lines(["box", "centres", "RMS error (rad/s²)", "cond"],
                        [["±30 deg", 5, 0.0123456, 1234.5], ["±60 deg", 9, None, math.nan],
                         ["wide", 3, "diverged at 3.2 s", np.float64(2.0)]],
                        align="lrrr", formats=[None, None, ".3g", ".2g"])
    assert lines == ["| box | centres | RMS error (rad/s²) | cond |",
                     "|---|---:|---:|---:|",
                     "| ±30 deg | 5 | 0.0123 | 1.2e+03 |",
                     "| ±60 deg | 9 | – | – |",
                     "| wide | 3 | diverged at 3.2 s | 2 |"]


def test_one_format_for_every_column_a_callable_and_a_mapping():
    assert table(["x", "y"], [[1.23456, 2]], formats=".2f") == "| x | y |\n|---|---|\n| 1.23 | 2.00 |"
    assert table(["x", "y"], [[0.5, 0.25]], formats=lambda v: f"{100 * v:g} %") == (
        "| x | y |\n|---|---|\n| 50 % | 25 % |")
    assert table(["name", "x", "y"], [["a", 1 / 3, 2 / 3]], formats={"x": ".2g", 2: ".1f"}, missing="n/a") == (
        "| name | x | y |\n|---|---|---|\n| a | 0.33 | 0.7 |")
    assert table(["x"], [[None]], formats=".3g", missing="open") == "| x |\n|---|\n| open |"


def test_booleans_are_words_not_numbers():
    assert cell(True, ".3g") == "True"
    assert cell(0.5, None) == "0.5"
    assert cell(None) == "None"  # no format: written as given


def test_a_pipe_inside_a_cell_stays_in_its_cell():
    assert table(["max |e| (deg)"], [["|phi| p"]]) == "| max \\|e\\| (deg) |\n|---|\n| \\|phi\\| p |"
    assert table(["|e|"], [], escape=False) == "| |e| |\n|---|"


def test_records_picks_columns_by_key():
    rows = [{"law": "MRAC", "rms": 0.5, "other": 1}, {"law": "L1", "rms": 0.25, "other": 2}]
    assert records(rows, {"law": "law", "RMS (deg)": "rms"}, align="lr", formats={"RMS (deg)": ".1f"}) == (
        "| law | RMS (deg) |\n|---|---:|\n| MRAC | 0.5 |\n| L1 | 0.2 |")


@pytest.mark.parametrize("call, message", [
    (lambda: table(["a", "b"], [], align="l"), "markdown table: align gives 1 columns ('l'), the header has 2"),
    (lambda: table(["a"], [], align="x"), "markdown table: align 'x' is not one of l, r, c (left, right, center)"),
    (lambda: table(["a", "b"], [[1]]), "markdown table: row 0 has 1 cells, the header has 2: [1]"),
    (lambda: table(["a", "b"], [], formats=[".3g"]), "markdown table: formats gives 1 columns, the header has 2"),
    (lambda: table(["a"], [], formats={"b": ".3g"}), "markdown table: formats names column 'b', not in the header ['a']"),
    (lambda: table([], []), "markdown table: no columns (the header is empty)"),
])
def test_bad_arguments_say_what_is_wrong(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert str(error.value) == message


def test_ground_floor_imports_nothing_of_the_package():
    source = open(markdown.__file__, encoding="utf-8").read()
    assert "from ." not in source and "import fsmrac_cli" not in source
