"""Free-decay period and damping ratio of one channel of a `.out` (OpenFAST text layout).

usage: python3 decay.py FILE.out CHANNEL [T_START_S]

Period: mean time between downward zero crossings of (x - x_end), x_end the mean of the last
20 % of the record (the equilibrium). Damping ratio: from the logarithmic decrement of
successive positive peaks, delta = ln(x_k / x_k+1), zeta = delta / sqrt(4 pi^2 + delta^2),
averaged over the first three peak pairs.
"""
import math
import sys


def read(path):
    lines = open(path).read().split("\n")
    names = lines[6].split("\t")
    rows = [[float(v) for v in l.split("\t")] for l in lines[8:] if l.strip()]
    return names, rows


def decay(t, x):
    n = len(x)
    eq = sum(x[int(0.8 * n):]) / (n - int(0.8 * n))
    y = [v - eq for v in x]
    cross = []
    for i in range(1, n):
        if y[i - 1] > 0.0 >= y[i]:
            cross.append(t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i]))
    period = (cross[-1] - cross[0]) / (len(cross) - 1) if len(cross) >= 2 else float("nan")
    peaks = [y[i] for i in range(1, n - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1] and y[i] > 0]
    zs = []
    for k in range(min(3, len(peaks) - 1)):
        d = math.log(peaks[k] / peaks[k + 1])
        zs.append(d / math.sqrt(4 * math.pi ** 2 + d * d))
    zeta = sum(zs) / len(zs) if zs else float("nan")
    return period, zeta


if __name__ == "__main__":
    names, rows = read(sys.argv[1])
    c = names.index(sys.argv[2])
    t0 = float(sys.argv[3]) if len(sys.argv) > 3 else 0.0
    t = [r[0] for r in rows if r[0] >= t0]
    x = [r[c] for r in rows if r[0] >= t0]
    p, z = decay(t, x)
    print(f"{sys.argv[2]}: period {p:.2f} s, damping ratio {z:.4f}")
