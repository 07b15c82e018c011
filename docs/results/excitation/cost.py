"""Cost of the detector's excitation on a fault-free run (docs/design/detector.md §9).

Usage, from a directory with the two simulate runs of one wind speed W:
    hydropitch simulate --wind-mps W --out off-W
    hydropitch simulate --wind-mps W --config exon.json --out on-W
    python3 cost.py W [W ...]
with exon.json = {"detector": {"excitation": {"enabled": true}}}. Prints, for blade 1 and the
rotor, each quantity without and with the excitation over 20 s to the end, from the DLL log
(off-W/simulate.hydropitch.out, every call) and simulate.out (OpenFAST's text layout).
"""
import math
import sys


def load(path):
    lines = open(path).read().split("\n")
    names = [x.strip() for x in lines[6].split("\t")]
    rows = [[float(v) for v in l.split()] for l in lines[8:] if l.strip()]
    return {k: i for i, k in enumerate(names)}, rows


def rms(v):
    return math.sqrt(sum(x * x for x in v) / len(v))


def std(v):
    m = sum(v) / len(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / len(v))


def ripple(v, n=4):
    """RMS of v minus its moving average over n samples (the probe's period at H = 2)."""
    d = [v[i] - sum(v[i - n // 2:i + n // 2]) / n for i in range(n, len(v) - n)]
    return rms(d)


def stats(run, t0=20.0):
    ix, r = load(run + "/simulate.hydropitch.out")
    r = [x for x in r if x[0] >= t0]
    t = r[-1][0] - r[0][0]
    xs = [x[ix["Xvs1"]] for x in r]
    o = {
        "pitch ripple (deg RMS)": ripple([x[ix["BldPitch1"]] for x in r]),
        "beta - beta_C (deg RMS)": rms([x[ix["BldPitch1"]] - x[ix["BlPitchC1"]] for x in r]),
        "spool RMS (mm)": rms(xs),
        "spool travel (mm/s)": sum(abs(xs[i + 1] - xs[i]) for i in range(len(xs) - 1)) / t,
        "valve voltage RMS (V)": rms([x[ix["U1"]] for x in r]),
        "p_A ripple (bar RMS)": ripple([x[ix["PA1"]] for x in r]),
        "p_B ripple (bar RMS)": ripple([x[ix["PB1"]] for x in r]),
        "largest DetStat (3 blades)": max(
            max(x[ix["DetStat%d" % b]] for x in r) for b in (1, 2, 3)
        ),
    }
    ix, r = load(run + "/simulate.out")
    r = [x for x in r if x[0] >= t0]
    for c in ("RotSpeed", "GenPwr", "RotThrust"):
        v = [x[ix[c]] for x in r]
        o[c + " mean"] = sum(v) / len(v)
        o[c + " std"] = std(v)
        o[c + " max"] = max(v)
    return o


for w in sys.argv[1:]:
    off, on = stats("off-" + w), stats("on-" + w)
    print("==", w, "m/s: without, with the excitation")
    for k in off:
        print(f"  {k:28s} {off[k]:12.5g} {on[k]:12.5g}")
