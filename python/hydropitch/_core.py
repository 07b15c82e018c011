"""simulate, read_out and dll_path."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any, Callable, Dict, Optional, Union

from . import _native
from ._channels import Channels

PathLike = Union[str, "os.PathLike[str]"]
ConfigLike = Union[None, PathLike, Dict[str, Any]]


def _progress_bar(label: str) -> Callable[[float, float], None]:
    """A one-line progress bar on stderr (only when stderr is a terminal)."""

    def show(done: float, total: float) -> None:
        frac = min(max(done / total, 0.0), 1.0) if total else 1.0
        bar = "#" * int(40 * frac)
        sys.stderr.write(f"\r  [{bar:<40}] {done:.0f}/{total:.0f} {label}")
        if frac >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def _progress(progress: Union[bool, Callable, None], label: str) -> Optional[Callable]:
    if callable(progress):
        return progress
    if progress is True or (progress is None and sys.stderr.isatty()):
        return _progress_bar(label)
    return None


def simulate(
    config: ConfigLike = None,
    wind: Union[float, PathLike] = 17.0,
    duration_s: float = 600.0,
    *,
    turbulence: Optional[str] = None,
    seed: int = 1,
    dt_out_s: Optional[float] = None,
    out: Optional[PathLike] = None,
    format: str = "text",
    progress: Union[bool, Callable[[float, float], Any], None] = None,
) -> Channels:
    """Run the closed loop on the built-in NREL 5-MW rotor around the DLL's own controller
    session, in this process (the code of ``hydropitch simulate``).

    Parameters
    ----------
    config:
        The DLL's JSON parameters: a file path, a dict of the same keys, or ``None`` for the
        built-in defaults (healthy hydraulic actuators, monitoring detector).
    wind:
        Mean hub-height wind speed (m/s, between cut-in 3 and cut-out 25), or the path of a
        CSV wind series with columns ``time_s`` and ``wind_mps``.
    duration_s:
        Simulated time (s).
    turbulence:
        IEC 61400-1 normal turbulence class ``"A"``, ``"B"`` or ``"C"`` (Kaimal), or
        ``"none"`` for steady wind. Default ``"C"``, or ``"none"`` with a wind file.
    seed:
        Turbulence seed.
    dt_out_s:
        Output interval (s), a whole multiple of the controller interval 0.0125 s; default
        every call.
    out:
        Folder for ``simulate.out`` (or ``simulate.outb``) and the DLL's log, as the command
        line writes them. ``None``: no files (the DLL's log is switched off).
    format:
        ``"text"`` or ``"binary"`` (OpenFAST's ``.outb``), for the file in ``out``.
    progress:
        A callable ``f(simulated_s, duration_s)`` called once per simulated second, ``True``
        for a bar on stderr, ``False`` for none (default: a bar when stderr is a terminal).

    Returns
    -------
    Channels
        ``r["GenPwr"]`` (kW), ``r["BldPitch1"]`` (deg), ... as NumPy arrays; ``r.units``;
        ``r.to_pandas()``; ``r.info["e_iebp_rad2s"]`` (e_IEBP per blade, eq 22).
    """
    config_path = config_json = None
    if isinstance(config, dict):
        config_json = json.dumps(config)
    elif config is not None:
        config_path = os.fspath(config)
    wind_mps, wind_file = 17.0, None
    if isinstance(wind, (int, float)):
        wind_mps = float(wind)
    else:
        wind_file = os.fspath(wind)
    d = _native.simulate(
        config_path=config_path,
        config_json=config_json,
        wind_mps=wind_mps,
        turbulence=turbulence,
        seed=seed,
        wind_file=wind_file,
        duration_s=float(duration_s),
        dt_out_s=dt_out_s,
        out=None if out is None else os.fspath(out),
        format=format,
        progress=_progress(progress, "s simulated"),
    )
    return Channels._from_native(d)


def read_out(path: PathLike) -> Channels:
    """Read an OpenFAST output file: text ``.out`` or binary ``.outb`` (by the name's
    extension; FileFmtID 1-4), such as hydropitch's ``simulate.out(b)``, the DLL's log or a
    campaign case's file. Channels as NumPy arrays with their units."""
    p = os.fspath(path)
    d = _native.read_out(p)
    d["path"] = p
    return Channels._from_native(d)


def dll_path() -> Path:
    """The DISCON library bundled in this package, for ServoDyn's ``DLL_FileName``
    (``libhydropitch.so``; the same library ``cargo build --release --lib`` makes)."""
    lib = Path(__file__).resolve().parent / "lib"
    for name in ("libhydropitch.so", "libhydropitch.dylib", "hydropitch.dll"):
        if (lib / name).is_file():
            return lib / name
    raise FileNotFoundError(f"no DISCON library in {lib} (the package was built without it)")
