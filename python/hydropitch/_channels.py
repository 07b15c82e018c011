"""The channels of a run or an output file: NumPy arrays by OpenFAST channel name, with units."""

from __future__ import annotations

from typing import Any, Dict, Iterator, List, Mapping, Optional

import numpy as np


class Channels(Mapping[str, np.ndarray]):
    """Time series by channel name (``r["GenPwr"]``), in OpenFAST's units (``r.units["GenPwr"]``
    is ``"kW"``). ``Time`` (s) is the first channel.

    Attributes
    ----------
    names:
        Channel names in file order.
    units:
        Unit of each channel (without parentheses), by name.
    data:
        All channels as one ``(rows, channels)`` float64 array, columns in ``names`` order.
    info:
        What else the run reported (``e_iebp_rad2s``, ``warnings``, ``log_path``,
        ``out_path``, ``wind``, ``config``), or the file's path.
    """

    def __init__(self, names: List[str], units: List[str], data: np.ndarray, info: Optional[Dict[str, Any]] = None):
        if data.ndim != 2 or data.shape[1] != len(names):
            raise ValueError(f"{data.shape} values for {len(names)} channels")
        self.names: List[str] = list(names)
        self.units: Dict[str, str] = dict(zip(names, units))
        self.data: np.ndarray = data
        self.info: Dict[str, Any] = dict(info or {})
        self._index = {n: j for j, n in enumerate(self.names)}

    @classmethod
    def _from_native(cls, d: Dict[str, Any]) -> "Channels":
        names = d.pop("names")
        units = d.pop("units")
        flat = np.frombuffer(d.pop("data"), dtype="<f8")
        data = flat.reshape(-1, len(names)) if len(names) else flat.reshape(0, 0)
        return cls(names, units, data, d)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(f"no channel {name!r} (channels: {', '.join(self.names)})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    @property
    def time(self) -> np.ndarray:
        """The ``Time`` channel (s)."""
        return self["Time"]

    def to_pandas(self, units_in_columns: bool = False):
        """The channels as a pandas DataFrame (columns ``names``, or ``"GenPwr [kW]"`` with
        ``units_in_columns``); the units are also in ``df.attrs["units"]``. Needs pandas."""
        import pandas as pd

        cols = [f"{n} [{self.units[n]}]" for n in self.names] if units_in_columns else self.names
        df = pd.DataFrame(self.data, columns=cols)
        df.attrs["units"] = dict(self.units)
        return df

    @property
    def df(self):
        """:meth:`to_pandas`, or ``None`` when pandas is not installed."""
        try:
            return self.to_pandas()
        except ImportError:
            return None

    def __repr__(self) -> str:
        return f"Channels({self.data.shape[0]} rows x {len(self.names)} channels: {', '.join(self.names[:6])}{', ...' if len(self.names) > 6 else ''})"
