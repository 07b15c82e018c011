"""Type hints of the compiled bridge (python/src/lib.rs). Use the wrappers in hydropitch."""

from typing import Any, Callable, Dict, Optional

VERSION: str

def simulate(
    config_path: Optional[str] = None,
    config_json: Optional[str] = None,
    wind_mps: float = 17.0,
    turbulence: Optional[str] = None,
    seed: int = 1,
    wind_file: Optional[str] = None,
    duration_s: float = 600.0,
    dt_out_s: Optional[float] = None,
    out: Optional[str] = None,
    format: str = "text",
    progress: Optional[Callable[[float, float], Any]] = None,
) -> Dict[str, Any]: ...
def read_out(path: str) -> Dict[str, Any]: ...
def campaign_plan(
    matrix_path: Optional[str] = None,
    matrix_json: Optional[str] = None,
    out: Optional[str] = None,
    engine: str = "builtin",
    format: Optional[str] = None,
) -> Dict[str, Any]: ...
def campaign_run(
    matrix_path: Optional[str] = None,
    matrix_json: Optional[str] = None,
    out: Optional[str] = None,
    engine: str = "builtin",
    jobs: Optional[int] = None,
    format: Optional[str] = None,
    progress: Optional[Callable[[int, int, str, Optional[str]], Any]] = None,
) -> Dict[str, Any]: ...
def campaign_collect(
    matrix_path: Optional[str] = None,
    matrix_json: Optional[str] = None,
    out: Optional[str] = None,
    engine: str = "builtin",
) -> Dict[str, Any]: ...
