"""Fault campaigns from Python: the code of ``hydropitch campaign plan|run|collect``.

A matrix is a dict of the matrix file's keys (``docs/guide/campaigns.md``; every key optional, the
defaults are the paper's study) or the path of such a JSON file. Case folders, resuming,
``summary.csv``, ``summary.units.csv``, ``summary.md`` and the figures are those of the
command line.
"""

from __future__ import annotations

import csv
import json
import os
import sys
from typing import Any, Callable, Dict, List, Optional, Union

from . import _native

PathLike = Union[str, "os.PathLike[str]"]
MatrixLike = Union[PathLike, Dict[str, Any]]


def _matrix(matrix: MatrixLike) -> Dict[str, Any]:
    if isinstance(matrix, dict):
        return {"matrix_json": json.dumps(matrix)}
    return {"matrix_path": os.fspath(matrix)}


def plan(matrix: MatrixLike, out: Optional[PathLike] = None, *, engine: str = "builtin") -> Dict[str, Any]:
    """The matrix's cases (a list of dicts: ``case``, ``load_case``, ``wind_mps``,
    ``turbulence``, ``fault``, ``blade``, ``seed``, ``duration_s``, ``done``), which are
    finished under ``out``, and the estimated cost (``cpu_s_to_run``). Runs nothing."""
    return _native.campaign_plan(**_matrix(matrix), out=None if out is None else os.fspath(out), engine=engine)


def _bar(done: int, total: int, case: str, error: Optional[str]) -> None:
    mark = "failed" if error else "done"
    sys.stderr.write(f"\r  {done}/{total} cases ({case} {mark})\x1b[K")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def run(
    matrix: MatrixLike,
    out: PathLike,
    *,
    engine: str = "builtin",
    jobs: Optional[int] = None,
    format: Optional[str] = None,
    progress: Union[bool, Callable[[int, int, str, Optional[str]], Any], None] = None,
) -> Dict[str, Any]:
    """Run every unfinished case on ``jobs`` worker threads (default: all cores), skipping
    finished ones, then collect (as :func:`collect`).

    ``format``: ``"text"`` or ``"binary"`` case files (default: the matrix's
    ``output_format``, else binary). ``progress``: a callable
    ``f(cases_done, cases_to_run, case_id, error_or_None)`` called as each case ends, ``True``
    for a line on stderr, ``False`` for none (default: a line when stderr is a terminal).

    Returns the summary's paths (``summary_csv``, ``summary_units_csv``, ``summary_md``,
    ``figures``) and what ran: ``done``, ``skipped``, ``failed`` (``(case, message)``),
    ``missing``, ``wall_s``.
    """
    cb = progress if callable(progress) else (_bar if progress is True or (progress is None and sys.stderr.isatty()) else None)
    return _native.campaign_run(**_matrix(matrix), out=os.fspath(out), engine=engine, jobs=jobs, format=format, progress=cb)


def collect(matrix: MatrixLike, out: PathLike, *, engine: str = "builtin") -> Dict[str, Any]:
    """Summarise the finished cases under ``out`` into ``summary.csv`` (one row per case),
    ``summary.units.csv`` (its column names, then units), ``summary_by_fault.csv``,
    ``summary.md`` and the figures; returns their paths and the ``missing`` cases."""
    return _native.campaign_collect(**_matrix(matrix), out=os.fspath(out), engine=engine)


def read_summary(out: PathLike):
    """``out/summary.csv`` as a pandas DataFrame with the units of ``summary.units.csv`` in
    ``df.attrs["units"]`` (needs pandas), or, without pandas, ``(rows as dicts, units)``."""
    out = os.fspath(out)
    with open(os.path.join(out, "summary.units.csv"), newline="") as f:
        names, units = list(csv.reader(f))[:2]
    unit_of = dict(zip(names, units))
    try:
        import pandas as pd
    except ImportError:
        with open(os.path.join(out, "summary.csv"), newline="") as f:
            rows: List[Dict[str, str]] = list(csv.DictReader(f))
        return rows, unit_of
    df = pd.read_csv(os.path.join(out, "summary.csv"))
    df.attrs["units"] = unit_of
    return df
