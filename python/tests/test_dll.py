"""The bundled DISCON library."""

import ctypes

import hydropitch


def test_bundled_library_loads_and_exports_discon():
    p = hydropitch.dll_path()
    assert p.is_file() and p.name.startswith("libhydropitch")
    lib = ctypes.CDLL(str(p))
    assert hasattr(lib, "DISCON")
