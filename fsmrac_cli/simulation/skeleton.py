"""The one loop of every generated kernel, the scalar one (:mod:`.generator`) and the SIMD batch
one (:mod:`.lanes`): only their per-run parts differ."""

from __future__ import annotations

import textwrap


def _indent(text: str, level: int) -> str:
    return textwrap.indent(text, "    " * level) if text else ""


def loop_source(L: int, *, decorator: str, doc: str, setup: str, load: str, any_alive: str, shared_state: str,
                shared_setup: str, run_setup: str, shared_sample: str, sample: str, instant: str, record: str,
                step: str, check: str, shared_sample_end: str, shared_step: str, store: str,
                groups: str = "") -> str:
    """The one loop of every kernel (the scalar one and the SIMD batch one, simulation/lanes.py), its
    per-run parts given as source: groups of ``L`` runs, chunk by chunk, sample by sample; ``groups``:
    the expression of their number (default: whole groups, ``X.shape[0] // L``)."""
    return f'''
{decorator}
def kernel_{L}(n_begin, n_end, n_final, h, m, decimate, sample_begin, row_begin,
           X, P, VS, VSO, SP, SI, SV, SVO, SS, SSO, TAB, TABN, command, STREAM,
           record, wrecord, stop, reason, rows):
    """{doc}"""
    dt = m * h
    hh = 0.5 * h
    h6 = h / 6.0
    n_groups = {groups or f'X.shape[0] // {L}'}
{_indent(setup, 1)}
    row_end = row_begin
    S0 = SS.copy()
    for g in range(n_groups):
{_indent(load, 2)}
        if not {any_alive}:
            continue
        S = S0.copy()
{_indent(shared_state, 2)}
        n = n_begin
        k = n_begin // m
        j = 0
        r = 0.0
{_indent(shared_setup, 2)}
{_indent(run_setup, 2)}
        sample_count = 0
        record_count = (decimate - n_begin % decimate) % decimate
        row = row_begin
        complete = False
        dead = False
        for n in range(n_begin, n_end):
            sampling = sample_count == 0
            if sampling:
                sample_count = m
                j = k - sample_begin
                r = command[j]
{_indent(shared_sample, 4)}
{_indent(sample, 4)}
{_indent(instant, 3)}
            if record_count == 0:
{_indent(record, 4)}
                record_count = decimate
                row += 1
            record_count -= 1
            if n == n_final:
                complete = True
                break
{_indent(step, 3)}
{_indent(check, 3)}
            if sampling:
{_indent(shared_sample_end, 4)}
                k += 1
            sample_count -= 1
{_indent(shared_step, 3)}
            if not {any_alive}:
                dead = True
                break
        if complete or not dead:
            # element by element: a slice assignment makes numba compile its shape-mismatch error
            # path, about 2 s of the first kernel compiled in a process (half of it)
            for i_shared in range(SS.shape[0]):
                SS[i_shared] = S[i_shared]
            row_end = row
{_indent(store, 2)}
    return row_end
'''
