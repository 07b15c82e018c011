"""Loads with and without the detector's excitation in OpenFAST (docs/design/detector.md §9).

Usage:
    python3 openfast_loads.py OFF.out ON.out [T0_S]
OFF.out and ON.out are OpenFAST text outputs of the same case without and with
`"detector": {"excitation": {"enabled": true}}` (the campaign's
`cases/<case>/5MW_OC3Spar_DLL_WTurb_WavesIrr.out`). Over T0_S (default 30 s) to the end it
prints, per channel: mean, standard deviation and maximum of each run, the 20-Hz ripple (RMS of
the signal minus its moving average over the probe's period, 4 samples at DT_Out = 0.0125 s;
the definition of cost.py), and the short-term damage-equivalent load range at 1 Hz
(rainflow counting, half cycles as halves; Wöhler exponent m = 10 for the blade roots, 4 for
the tower and yaw bearing), with the ratio on / off. Pure Python, no packages.
"""
import math
import sys

CHANNELS = [
    ("BldPitch1", None), ("BldPitch3", None), ("RotSpeed", None), ("GenPwr", None),
    ("RotThrust", None), ("PtfmPitch", None),
    ("RootMxc1", 10), ("RootMyc1", 10), ("RootMzc1", 10),
    ("RootMxc3", 10), ("RootMyc3", 10), ("RootMzc3", 10),
    ("YawBrMyp", 4), ("TwrBsMxt", 4), ("TwrBsMyt", 4),
]


def load(path):
    lines = open(path).read().split("\n")
    k = next(i for i, l in enumerate(lines) if l.split() and l.split()[0] == "Time")
    names = lines[k].split()
    units = lines[k + 1].split()
    rows = []
    for l in lines[k + 2:]:
        if l.strip():
            rows.append([float(v) for v in l.split()])
    cols = {n: [r[i] for r in rows] for i, n in enumerate(names)}
    return cols, dict(zip(names, units))


def turning_points(x):
    out = [x[0]]
    for v in x[1:]:
        if v == out[-1]:
            continue
        if len(out) >= 2 and (out[-1] - out[-2]) * (v - out[-1]) > 0:
            out[-1] = v
        else:
            out.append(v)
    return out


def rainflow(x):
    """Ranges and counts (1 or 0.5), three-point method of ASTM E1049-85 §5.4.4."""
    stack, cycles = [], []
    for p in turning_points(x):
        stack.append(p)
        while len(stack) >= 3:
            r_new = abs(stack[-1] - stack[-2])
            r_old = abs(stack[-2] - stack[-3])
            if r_new < r_old:
                break
            if len(stack) == 3:
                cycles.append((r_old, 0.5))
                stack.pop(0)
            else:
                cycles.append((r_old, 1.0))
                last = stack.pop()
                stack.pop()
                stack.pop()
                stack.append(last)
    for a, b in zip(stack, stack[1:]):
        cycles.append((abs(b - a), 0.5))
    return cycles


def del_1hz(x, m, duration_s):
    s = sum(n * r ** m for r, n in rainflow(x))
    return (s / duration_s) ** (1.0 / m)


def ripple(x, w=4):
    d = [x[i] - sum(x[i - w + 1:i + 1]) / w for i in range(w - 1, len(x))]
    return math.sqrt(sum(v * v for v in d) / len(d))


def stats(x):
    n = len(x)
    mu = sum(x) / n
    return mu, math.sqrt(sum((v - mu) ** 2 for v in x) / n), max(x)


def main():
    off, units = load(sys.argv[1])
    on, _ = load(sys.argv[2])
    t0 = float(sys.argv[3]) if len(sys.argv) > 3 else 30.0
    i0 = next(i for i, t in enumerate(off["Time"]) if t >= t0 - 1e-9)
    j0 = next(i for i, t in enumerate(on["Time"]) if t >= t0 - 1e-9)
    dur = off["Time"][-1] - off["Time"][i0]
    print(f"{t0:g}-{off['Time'][-1]:g} s ({dur:g} s); off = {sys.argv[1]}, on = {sys.argv[2]}")
    print(f"{'channel':<10} {'unit':<7} {'mean off':>11} {'mean on':>11} {'std off':>10} "
          f"{'std on':>10} {'max off':>11} {'max on':>11} {'ripple off':>10} {'ripple on':>10} "
          f"{'DEL off':>10} {'DEL on':>10} {'on/off':>7}")
    for name, m in CHANNELS:
        if name not in off or name not in on:
            print(f"{name:<10} (not in the output)")
            continue
        a, b = off[name][i0:], on[name][j0:]
        (ma, sa, xa), (mb, sb, xb) = stats(a), stats(b)
        line = (f"{name:<10} {units.get(name, ''):<7} {ma:>11.5g} {mb:>11.5g} {sa:>10.4g} "
                f"{sb:>10.4g} {xa:>11.5g} {xb:>11.5g} {ripple(a):>10.3g} {ripple(b):>10.3g}")
        if m:
            da, db = del_1hz(a, m, dur), del_1hz(b, m, dur)
            line += f" {da:>10.4g} {db:>10.4g} {db / da:>7.4f}"
        print(line)


if __name__ == "__main__":
    main()
