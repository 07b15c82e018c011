#!/bin/bash
# Are two builds' outputs the same, byte for byte? (docs/results/bit-identity/README.md)
#
# usage: compare.sh REF_BIN NEW_BIN OUTDIR
#   REF_BIN, NEW_BIN: two `hydropitch` binaries (e.g. main's and a branch's
#   target/release/hydropitch; `cargo build --release` builds it with the DLL it loads).
# Runs `hydropitch simulate` with each, in OUTDIR/ref and OUTDIR/new:
#   def  the default 600 s (load case 3, 17 m/s, seed 1; the detector monitoring);
#   exc  exc.json, 200 s: the detector's excitation on, VCS on blade 3 at 60 s;
#   flt  flt.json, 200 s: VWV-M3 on blade 2 at 30 s, VEF-M1 on blade 1 at 50 s, VSL- on
#        blade 3 at 100 s (no two blades alike);
# and compares simulate.out, simulate.svg and the DLL's log (from its third line: the first
# two name the output folder). Prints one line per file; exits 1 if any differs or a run fails.
set -u
if [ $# -ne 3 ]; then sed -n '4,6p' "$0" >&2; exit 2; fi
ref=$1; new=$2; out=$3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
for side in ref new; do
  bin=$ref; [ $side = new ] && bin=$new
  rm -rf "$out/$side"; mkdir -p "$out/$side"
  ( cd "$out/$side" &&
    "$bin" simulate --out def > /dev/null &&
    "$bin" simulate --config "$here/exc.json" --duration-s 200 --out exc > /dev/null &&
    "$bin" simulate --config "$here/flt.json" --duration-s 200 --out flt > /dev/null ) ||
    { echo "a run of $bin failed" >&2; exit 1; }
done
status=0
for c in def exc flt; do
  for f in simulate.out simulate.svg; do
    if cmp -s "$out/ref/$c/$f" "$out/new/$c/$f"; then echo "$c/$f same"; else echo "$c/$f DIFFERENT"; status=1; fi
  done
  if cmp -s <(tail -n +3 "$out/ref/$c/simulate.hydropitch.out") <(tail -n +3 "$out/new/$c/simulate.hydropitch.out"); then
    echo "$c/log same"
  else
    echo "$c/log DIFFERENT"; status=1
  fi
done
exit $status
