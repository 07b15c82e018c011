"""Cho et al. (Wind Energy 2020), Figure 13 from Python: a valve spool seized on blade 3 at
TF = 100 s under LC3 (17 m/s, IEC class C), right of centre (VSL+, panel A) and left (VSL-,
panel B). Rows: spool position, blade pitch, rotor speed, aerodynamic torque, power.

    python examples/figure13.py [--out DIR] [--duration-s 600]

Runs the built-in NREL 5-MW rotor in process (hydropitch.simulate, the code of
``hydropitch simulate``) and writes DIR/figure13.png (needs matplotlib) and the two runs'
channels as DIR/figure13-VSL+.outb and DIR/figure13-VSL-.outb (OpenFAST binary). The built-in
rotor has one rotational degree of freedom and no platform, so panel rows match the paper's
qualitatively: VSL+ sends blade 3 to feather and the healthy blades to 0 deg while the rotor
slows; VSL- sends blade 3 to 0 deg, the others pitch up and the speed stays near rated.
"""

import argparse
from pathlib import Path

import hydropitch

T_FAULT_S = 100.0


def run(preset: str, duration_s: float, out: Path) -> hydropitch.Channels:
    config = {"faults": [{"blade": 3, "preset": preset, "t_on_s": T_FAULT_S}]}
    r = hydropitch.simulate(config=config, wind=17.0, turbulence="C", seed=1,
                            duration_s=duration_s, dt_out_s=0.05,
                            out=out / preset, format="binary")
    (out / preset / "simulate.outb").replace(out / f"figure13-{preset}.outb")
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out-fig13"))
    ap.add_argument("--duration-s", type=float, default=600.0)
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    runs = {p: run(p, a.duration_s, a.out) for p in ("VSL+", "VSL-")}
    for p, r in runs.items():
        after = r.time > T_FAULT_S + 100
        print(f"{p}: after {T_FAULT_S + 100:.0f} s  pitch 1/3 {r['BldPitch1'][after].mean():6.2f} / "
              f"{r['BldPitch3'][after].mean():6.2f} deg, rotor {r['RotSpeed'][after].mean():6.2f} rpm, "
              f"power {r['GenPwr'][after].mean():7.1f} kW")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no figure (the .outb files are written)")
        return
    rows = [("Xvs{b}", "spool x_vs (mm)"), ("BldPitch{b}", "pitch (deg)"), ("RotSpeed", "rotor speed (rpm)"),
            ("RtAeroMxh", "aero torque (N-m)"), ("GenPwr", "power (kW)")]
    fig, ax = plt.subplots(len(rows), 2, figsize=(11, 12), sharex=True)
    for k, (p, r) in enumerate(runs.items()):
        for i, (ch, label) in enumerate(rows):
            if "{b}" in ch:
                for b in (1, 2, 3):
                    ax[i, k].plot(r.time, r[ch.format(b=b)], lw=0.8, label=f"blade {b}")
                ax[i, k].legend(fontsize=7, loc="best")
            else:
                ax[i, k].plot(r.time, r[ch], lw=0.8)
            ax[i, k].set_ylabel(label)
            ax[i, k].axvline(T_FAULT_S, color="k", lw=0.5, ls=":")
        ax[0, k].set_title(f"({'AB'[k]}) {p} on blade 3 at {T_FAULT_S:.0f} s, LC3")
        ax[-1, k].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(a.out / "figure13.png", dpi=120)
    print(f"wrote {a.out / 'figure13.png'}")


if __name__ == "__main__":
    main()
