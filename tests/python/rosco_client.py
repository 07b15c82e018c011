"""ROSCO's Python toolbox as a real client of hydropitch.

Runs rosco.toolbox.control_interface.ControllerInterface (ctypes, DISCON) inside
rosco.toolbox.sim.Sim (a one-degree-of-freedom rotor on the NREL 5-MW Cp surfaces) on a
10 -> 17 m/s wind step, 300 s, twice in one process, and checks that the rotor settles at rated
speed (12.1 rpm +- 1 %) with a realistic pitch, and that both runs are identical.

Usage: rosco_client.py LIBRARY CP_FILE WORKDIR
Prints one JSON line with the measured numbers; exits non-zero when a check fails.
The parameter file passed is the working folder, as ROSCO's toolbox does for an empty one:
hydropitch then runs on its built-in defaults (hydraulic actuators, OC3-Hywind gains).
"""
import json
import os
import sys

import numpy as np

from rosco.toolbox import control_interface as ROSCO_ci
from rosco.toolbox import sim as ROSCO_sim
from rosco.toolbox import turbine as ROSCO_turbine
from rosco.toolbox.utilities import load_from_txt

LIB, CP_FILE, WORKDIR = sys.argv[1], sys.argv[2], sys.argv[3]
DT = 0.025
T_END = 300.0
T_STEP = 100.0


def nrel5mw():
    """The NREL 5-MW rotor as Sim needs it (Jonkman et al. 2009, NREL/TP-500-38060)."""
    params = dict(rotor_inertia=0, rated_rotor_speed=12.1 * np.pi / 30, v_min=3.0, v_rated=11.4,
                  v_max=25.0, max_pitch_rate=0.1396, max_torque_rate=15000.0, rated_power=5e6,
                  bld_edgewise_freq=0, TSR_operational=7.5, bld_flapwise_freq=0)
    t = ROSCO_turbine.Turbine(params)
    pitch, tsr, cp, ct, cq = load_from_txt(CP_FILE)
    t.Cp = ROSCO_turbine.RotorPerformance(cp, pitch, tsr)
    t.Ct = ROSCO_turbine.RotorPerformance(ct, pitch, tsr)
    t.Cq = ROSCO_turbine.RotorPerformance(cq, pitch, tsr)
    t.rotor_radius = 63.0
    t.Ng = 97.0
    t.rho = 1.225
    # Rotor (hub 115 926 + 3 blades x 11 776 047) + generator 534.116 x 97^2, kg m^2 (LSS).
    t.J = 115926.0 + 3 * 11776047.0 + 534.116 * 97.0**2
    t.GBoxEff = 100.0
    t.GenEff = 94.4
    return t


def run():
    t_array = np.arange(0.0, T_END + DT / 2, DT)
    ws = np.where(t_array < T_STEP, 10.0, 17.0)
    ci = ROSCO_ci.ControllerInterface(LIB, param_filename=WORKDIR, DT=DT, sim_name="rosco-client")
    sim = ROSCO_sim.Sim(nrel5mw(), ci)
    sim.sim_ws_series(t_array, ws, rotor_rpm_init=11.0, make_plots=False)
    return t_array, sim


os.chdir(WORKDIR)
runs = [run() for _ in range(2)]
t, a = runs[0]
_, b = runs[1]
identical = all(np.array_equal(getattr(a, k), getattr(b, k))
                for k in ("rot_speed", "gen_torque", "bld_pitch", "gen_power"))
settle = t >= T_END - 50.0
rpm = a.rot_speed[settle] * 30 / np.pi
pitch_deg = np.rad2deg(a.bld_pitch[settle])
below = (t > T_STEP - 20) & (t < T_STEP)
out = dict(
    identical=bool(identical),
    rpm_mean=float(rpm.mean()), rpm_min=float(rpm.min()), rpm_max=float(rpm.max()),
    pitch_deg_mean=float(pitch_deg.mean()),
    pitch_deg_before_step=float(np.rad2deg(a.bld_pitch[below]).mean()),
    power_mw_mean=float(a.gen_power[settle].mean() / 1e6),
    finite=bool(np.all(np.isfinite(a.rot_speed)) and np.all(np.isfinite(a.bld_pitch))),
    log_exists=os.path.exists(os.path.join(WORKDIR, "rosco-client.hydropitch.out")),
)
print(json.dumps(out))
ok = (out["identical"] and out["finite"] and out["log_exists"]
      and abs(out["rpm_min"] / 12.1 - 1) <= 0.01 and abs(out["rpm_max"] / 12.1 - 1) <= 0.01
      and 10.0 <= out["pitch_deg_mean"] <= 17.0 and out["pitch_deg_before_step"] < 3.0)
sys.exit(0 if ok else 1)
