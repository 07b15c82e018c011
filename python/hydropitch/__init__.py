"""hydropitch from Python: the NREL 5-MW / OC3-Hywind baseline controller with hydraulic
blade-pitch actuators, valve faults and the fault detector, run in this process by the same
Rust code as the ``hydropitch`` command line and the DISCON library.

- :func:`simulate` runs the closed loop on the built-in NREL 5-MW rotor and returns the
  channels as NumPy arrays (OpenFAST's names and units);
- :mod:`hydropitch.campaign` plans, runs and collects fault campaigns (``plan``, ``run``,
  ``collect``) over a matrix given as a dict or a file;
- :func:`read_out` reads OpenFAST text ``.out`` and binary ``.outb`` files;
- :func:`dll_path` is the bundled DISCON library for ServoDyn's ``DLL_FileName``.
"""

from __future__ import annotations

from ._channels import Channels
from ._core import dll_path, read_out, simulate
from . import campaign

__version__: str
from ._native import VERSION as __version__  # noqa: E402

__all__ = ["Channels", "campaign", "dll_path", "read_out", "simulate", "__version__"]
