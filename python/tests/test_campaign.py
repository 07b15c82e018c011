"""hydropitch.campaign against the command line's campaign."""

import json
import subprocess

import numpy as np
from openfast_io.FAST_output_reader import FASTOutputFile

from hydropitch import campaign

# The docs' example matrix (docs/guide/campaigns.md), made tiny: one load case, two faults, one seed,
# 20 s.
MATRIX = {
    "load_cases": [{"wind_mps": 14, "turbulence": "C"}],
    "faults": ["none", "VSL+"],
    "blade": 3,
    "t_fault_s": 10,
    "seeds": [1],
    "duration_s": 20,
}


def test_python_campaign_gives_the_command_lines_summary(tmp_path, exe):
    m = tmp_path / "m.json"
    m.write_text(json.dumps(MATRIX))
    subprocess.run([str(exe), "campaign", "run", "--jobs", "2", "--matrix", str(m), "--out", str(tmp_path / "cli")],
                   check=True, capture_output=True)
    seen = []
    plan = campaign.plan(MATRIX)
    assert [c["case"] for c in plan["cases"]] == ["lc1-14mps-none-s1", "lc1-14mps-VSL+-s1"]
    assert not any(c["done"] for c in plan["cases"])
    r = campaign.run(MATRIX, tmp_path / "py", jobs=2, progress=lambda *a: seen.append(a))
    assert sorted(r["done"]) == ["lc1-14mps-VSL+-s1", "lc1-14mps-none-s1"] and r["failed"] == []
    assert [s[:2] for s in seen] == [(1, 2), (2, 2)]
    for f in ["summary.csv", "summary.units.csv", "summary_by_fault.csv"]:
        assert (tmp_path / "py" / f).read_text() == (tmp_path / "cli" / f).read_text(), f
    # summary.md too, but for the line naming the matrix (a dict here, the file there).
    md = [(tmp_path / d / "summary.md").read_text().splitlines() for d in ("py", "cli")]
    assert md[0][2] == "Matrix `<matrix dict>`: 2 cases, 2 finished and checked."
    assert md[0][:2] + md[0][3:] == md[1][:2] + md[1][3:]
    # Resuming: a second run skips both; plan sees them finished.
    r2 = campaign.run(str(m), tmp_path / "py", progress=False)
    assert r2["done"] == [] and len(r2["skipped"]) == 2
    assert all(c["done"] for c in campaign.plan(MATRIX, tmp_path / "py")["cases"])
    # The case files are OpenFAST binary outputs openfast-io reads.
    f = FASTOutputFile(str(tmp_path / "py/cases/lc1-14mps-VSL+-s1/lc1-14mps-VSL+-s1.outb"))
    d = np.asarray(f.data)
    assert f.info["attribute_names"][:7] == ["Time", "Wind1VelX", "RtVAvgxh", "RotSpeed", "GenSpeed", "GenTq", "GenPwr"]
    assert abs(d[-1, 0] - 20) < 1e-9 and np.allclose(np.diff(d[:, 0]), 0.05)


def test_units_sidecar_names_then_units_and_collect(tmp_path):
    small = dict(MATRIX, faults=["none"], duration_s=12)
    campaign.run(small, tmp_path, progress=False, format="text")
    assert (tmp_path / "cases/lc1-14mps-none-s1/lc1-14mps-none-s1.out").is_file()
    names, units = (tmp_path / "summary.units.csv").read_text().splitlines()
    assert names == (tmp_path / "summary.csv").read_text().splitlines()[0]
    u = dict(zip(names.split(","), units.split(",")))
    assert u["wind_mps"] == "m/s" and u["e_iebp"] == "rad^2-s" and u["rms_GenPwr"] == "kW" and u["nrms_GenPwr"] == "-"
    c = campaign.collect(small, tmp_path)
    assert c["missing"] == [] and c["cases"] == 1
