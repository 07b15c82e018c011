#!/usr/bin/env python3
"""Detection per preset over a campaign's summary.csv (docs/design/detector.md §7 (d), §9 (d)).

Usage: python3 detection_table.py DIR/summary.csv
Prints, per preset summed over the load cases: runs, right blade and class, the classes
reported, runs where another blade alarmed, delay median and maximum (s), runs right and
within the detector's targets (VSL±, VCS 0.1 s; VWV 1 s; VEF 6 s), and for the fault-free runs the
alarms and the largest detector statistic as a fraction of its threshold.
"""
import csv
import statistics
import sys
from collections import Counter, OrderedDict

TARGET = {"VSL": 0.1, "VCS": 0.1, "VWV": 1.0, "VEF": 6.0}
# det_class is the FaultClass bitmask of the log (1 VEF, 2 VSL, 4 VWV, 8 VCS).
NAME = {"1": "VEF", "2": "VSL", "4": "VWV", "8": "VCS"}
rows = list(csv.DictReader(open(sys.argv[1])))
by = OrderedDict()
for r in rows:
    by.setdefault(r["fault"], []).append(r)

def num(s):
    return float(s) if s not in ("", None) else None

print("| preset | runs | right blade and class | classes reported | other blade alarmed "
      "| delay median, right runs (s) | delay max, right runs (s) | right and within the target |")
print("|---|---|---|---|---|---|---|---|")
for f, rs in by.items():
    if f == "none":
        continue
    fam = f.rstrip("+-").split("-")[0]
    target = TARGET[fam]
    blade = rs[0]["blade"]
    cls = lambda r: NAME.get(r["det_class"].split(".")[0], r["det_class"] or "none")
    classes = Counter(cls(r) for r in rs)
    right = [r for r in rs if cls(r) == fam and r["det_blades"] == blade]
    others = sum(1 for r in rs if r["det_others_alarm_s"] not in ("",))
    delays = [num(r["det_delay_s"]) for r in right if num(r["det_delay_s"]) is not None]
    within = sum(1 for r in right if num(r["det_delay_s"]) is not None
                 and num(r["det_delay_s"]) <= target + 1e-9)
    cl = ", ".join(f"{k} {v}" for k, v in classes.most_common())
    med = f"{statistics.median(delays):.4g}" if delays else "-"
    mx = f"{max(delays):.4g}" if delays else "-"
    print(f"| {f} | {len(rs)} | {len(right)} | {cl} | {others} | {med} | {mx} "
          f"| {within} (≤ {target:g} s) |")
ff = by.get("none", [])
if ff:
    alarms = sum(1 for r in ff if r["det_alarm_s"] not in ("",))
    stats = [(num(r["det_max_stat"]), r["case"]) for r in ff]
    worst = max(stats)
    false = sum(int(float(r["det_false_alarm"] or 0)) for r in rows)
    print()
    print(f"fault-free runs: {len(ff)}, alarms {alarms}; largest DetStat {worst[0]:.3f} of the "
          f"threshold ({worst[1]}); runs with a false alarm (any case): {false}")
