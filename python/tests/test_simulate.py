"""hydropitch.simulate in process, its files, and openfast-io reading them."""

import numpy as np
import pytest
from openfast_io.FAST_output_reader import FASTOutputFile

import hydropitch
from conftest import outb_scaling, text_half_ulps


def test_simulate_60_s_above_rated_makes_rated_power():
    r = hydropitch.simulate(duration_s=60, progress=False)
    # 17 m/s, IEC class C: above rated, the controller holds the generator near 5 MW (constant
    # torque above rated: power follows the speed's excursions).
    assert r.units["GenPwr"] == "kW"
    assert r.units["BldPitch1"] == "deg"
    p = r["GenPwr"]
    assert 4500 < p.mean() < 5750, p.mean()
    t = r.time
    assert t[0] == 0 and abs(t[-1] - 60) < 1e-9
    assert np.allclose(np.diff(t), 0.0125)
    # Above rated the blades are pitched (about 10-15 deg at 17 m/s), not at fine pitch.
    assert 5 < r["BldPitch1"].mean() < 20
    e = r.info["e_iebp_rad2s"]
    assert len(e) == 3 and all(x >= 0 for x in e)
    assert r.info["log_path"] is None and r.info["out_path"] is None


def test_progress_is_called_per_simulated_second_and_dt_out_decimates():
    seen = []
    r = hydropitch.simulate(duration_s=5, dt_out_s=0.05, progress=lambda t, T: seen.append((t, T)))
    assert len(seen) == 5 and seen[-1][1] == 5
    assert np.allclose(np.diff(r.time), 0.05)
    with pytest.raises(ValueError, match="whole multiple"):
        hydropitch.simulate(duration_s=1, dt_out_s=0.03)


def test_bad_inputs_raise_with_the_input_named():
    with pytest.raises(ValueError, match="cut-out"):
        hydropitch.simulate(wind=30, duration_s=1)
    with pytest.raises(ValueError, match="nonsense_key"):
        hydropitch.simulate(config={"nonsense_key": 1}, duration_s=1)


def test_pandas_frame_has_the_channels_and_units():
    pd = pytest.importorskip("pandas")
    r = hydropitch.simulate(duration_s=2, turbulence="none", progress=False)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == r.names and df.attrs["units"]["GenTq"] == "kN-m"
    assert np.array_equal(df["GenPwr"].to_numpy(), r["GenPwr"])


def _compare_binary_to_text(outb, out):
    """openfast-io reads both; same names and units; every binary value equals the text's to
    the text's precision plus half an int16 level (OpenFAST's compression)."""
    b, t = FASTOutputFile(str(outb)), FASTOutputFile(str(out))
    assert b.info["attribute_names"] == t.info["attribute_names"]
    assert b.info["attribute_units"] == t.info["attribute_units"]
    db, dt = np.asarray(b.data, float), np.asarray(t.data, float)
    assert db.shape == dt.shape, (db.shape, dt.shape)
    scl, _ = outb_scaling(outb)
    tol = text_half_ulps(out) * (1 + 1e-9)
    tol[:, 1:] += 0.5 / scl * (1 + 1e-6)
    # Time: OpenFAST's layout stores a start and a step; the DLL log's text prints the host's
    # single-precision time record, within half a float32 ulp of that grid.
    tol[:, 0] += np.abs(dt[:, 0]) * 2.0**-24 + 1e-9
    err = np.abs(db - dt)
    j = np.unravel_index(np.argmax(err - tol), err.shape)
    assert np.all(err <= tol), (b.info["attribute_names"][j[1]], err[j], tol[j])
    # hydropitch's own reader decodes exactly as openfast-io does.
    own = hydropitch.read_out(outb)
    assert own.names == b.info["attribute_names"]
    assert np.allclose(own.data, db, rtol=0, atol=1e-12 * (1 + np.abs(db).max()))
    return db, dt


def test_binary_files_read_by_openfast_io_equal_the_text_files(tmp_path):
    kw = dict(duration_s=30, dt_out_s=0.05, progress=False)
    rt = hydropitch.simulate(out=tmp_path / "t", format="text", **kw)
    rb = hydropitch.simulate(out=tmp_path / "b", format="binary", config={"log": {"format": "binary"}}, **kw)
    # The same run: the in-memory channels are the same numbers whatever the file.
    assert np.array_equal(rt.data, rb.data)
    _compare_binary_to_text(tmp_path / "b/simulate.outb", tmp_path / "t/simulate.out")
    # The DLL's own log, binary against text; its .rows file is gone after a normal end.
    _compare_binary_to_text(tmp_path / "b/simulate.hydropitch.outb", tmp_path / "t/simulate.hydropitch.out")
    assert not (tmp_path / "b/simulate.hydropitch.outb.rows").exists()
    # Text: the file's values are the in-memory ones to the printed precision.
    t = FASTOutputFile(str(tmp_path / "t/simulate.out"))
    assert np.all(np.abs(np.asarray(t.data) - rt.data) <= text_half_ulps(tmp_path / "t/simulate.out") * (1 + 1e-9) + 1e-12)
    # Size: the compressed layout is at most a quarter of the text.
    for a, b in [("simulate.out", "simulate.outb"), ("simulate.hydropitch.out", "simulate.hydropitch.outb")]:
        st, sb = (tmp_path / "t" / a).stat().st_size, (tmp_path / "b" / b).stat().st_size
        assert sb <= st / 4, (a, st, sb)


def test_read_out_reads_text_and_rejects_a_cut_binary(tmp_path):
    hydropitch.simulate(duration_s=2, out=tmp_path, format="binary", progress=False)
    p = tmp_path / "simulate.outb"
    good = hydropitch.read_out(p)
    assert good.data.shape[0] == 161
    cut = tmp_path / "cut.outb"
    cut.write_bytes(p.read_bytes()[:-3])
    with pytest.raises(ValueError, match="cut short"):
        hydropitch.read_out(cut)
    text = hydropitch.read_out(tmp_path / "simulate.hydropitch.out")
    assert text.units["GenSpeed"] == "rpm" and text.data.shape[0] == 161
