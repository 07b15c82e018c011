"""NRMS (the paper's eq 23) of channels between a fault case and its fault-free case.

usage: python3 nrms.py FAULT.out|.outb FAULTFREE.out|.outb T_START_S T_END_S [CHANNEL,...]

NRMS_X = RMS(X over the window, fault) / RMS(X over the window, fault-free), RMS = sqrt(mean(x^2)).
"""
import sys

import numpy as np

from compare import read_out, read_outb, window

DEFAULT = "PtfmYaw,PtfmPitch,PtfmRoll,TwrBsMzt,TwrBsMyt"


def load(p):
    return read_outb(p) if p.endswith(".outb") else read_out(p)


def main():
    a, b = load(sys.argv[1]), load(sys.argv[2])
    t0, t1 = float(sys.argv[3]), float(sys.argv[4])
    a, b = window(a, t0, t1), window(b, t0, t1)
    chans = (sys.argv[5] if len(sys.argv) > 5 else DEFAULT).split(",")
    rms = lambda x: float(np.sqrt(np.mean(x * x)))
    print(" ".join(f"{c} {rms(a[c]) / rms(b[c]):.3f}" for c in chans))


if __name__ == "__main__":
    main()
