"""Read an OpenFAST text .out with openfast-io's FASTOutputFile (an independent reader) and
print, as JSON, its channel names, units, row count and per-channel mean, std and max.
Used by tests/python_readers.rs, which compares these with hydropitch's own statistics.

usage: python read_out.py FILE.out
"""
import json
import sys

import numpy as np
from openfast_io.FAST_output_reader import FASTOutputFile


def main(path):
    f = FASTOutputFile(path)
    data = np.asarray(f.data, dtype=float)
    names = f.info["attribute_names"]
    units = f.info["attribute_units"]
    out = {
        "names": names,
        "units": units,
        "rows": int(data.shape[0]),
        "mean": {n: float(np.mean(data[:, j])) for j, n in enumerate(names)},
        "std": {n: float(np.std(data[:, j])) for j, n in enumerate(names)},
        "max": {n: float(np.max(data[:, j])) for j, n in enumerate(names)},
    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
