"""Side-by-side statistics of the floating channels: OpenFAST (.outb) against hydropitch
simulate (.out, OpenFAST text layout).

usage: python3 compare.py OPENFAST.outb OURS.out T_START_S T_END_S [CHANNEL,...]

For each channel: mean and standard deviation over [T_START_S, T_END_S] in both, their
relative difference, and the frequency of the largest peak of each periodogram (Hann window,
mean removed). Reads the .outb with openfast-io (`pip install openfast-io`).
"""
import sys

import numpy as np

DEFAULT = "PtfmSurge,PtfmPitch,PtfmHeave,PtfmRoll,PtfmYaw,TwrBsMxt,TwrBsMyt,TwrBsMzt,FAIRTEN1,RotThrust,GenPwr,BldPitch1"


def read_out(path):
    lines = open(path).read().split("\n")
    names = lines[6].split("\t")
    d = np.array([[float(v) for v in l.split("\t")] for l in lines[8:] if l.strip()])
    return {n: d[:, i] for i, n in enumerate(names)}


def read_outb(path):
    from openfast_io.FAST_output_reader import FASTOutputFile

    df = FASTOutputFile(path).toDataFrame()
    out = {}
    for c in df.columns:
        out[c.split("_[")[0].split(" [")[0].strip()] = df[c].to_numpy()
    # MAP++ names the fairlead tensions T[1], T[2], T[3].
    for k in (1, 2, 3):
        if f"T[{k}]" in out:
            out[f"FAIRTEN{k}"] = out[f"T[{k}]"]
    return out


def window(d, t0, t1):
    m = (d["Time"] >= t0) & (d["Time"] <= t1)
    return {k: v[m] for k, v in d.items()}


def peak_hz(t, x):
    x = x - x.mean()
    dt = t[1] - t[0]
    f = np.fft.rfftfreq(len(x), dt)
    p = np.abs(np.fft.rfft(x * np.hanning(len(x)))) ** 2
    p[0] = 0
    return f[np.argmax(p)]


def main():
    of = read_outb(sys.argv[1]) if sys.argv[1].endswith(".outb") else read_out(sys.argv[1])
    us = read_out(sys.argv[2])
    t0, t1 = float(sys.argv[3]), float(sys.argv[4])
    chans = (sys.argv[5] if len(sys.argv) > 5 else DEFAULT).split(",")
    of, us = window(of, t0, t1), window(us, t0, t1)
    print(f"window {t0}-{t1} s")
    print("| channel | OpenFAST mean | ours mean | diff | OpenFAST std | ours std | diff | OpenFAST peak Hz | ours peak Hz |")
    print("|---|---|---|---|---|---|---|---|---|")
    for c in chans:
        if c not in of or c not in us:
            print(f"| {c} | missing in {'OpenFAST' if c not in of else 'ours'} |")
            continue
        a, b = of[c], us[c]
        ma, mb, sa, sb = a.mean(), b.mean(), a.std(), b.std()
        dm = (mb - ma) / abs(ma) * 100 if ma != 0 else float("nan")
        ds = (sb - sa) / sa * 100 if sa != 0 else float("nan")
        print(
            f"| {c} | {ma:.4g} | {mb:.4g} | {dm:+.1f} % | {sa:.4g} | {sb:.4g} | {ds:+.1f} % | "
            f"{peak_hz(of['Time'], a):.3f} | {peak_hz(us['Time'], b):.3f} |"
        )


if __name__ == "__main__":
    main()
