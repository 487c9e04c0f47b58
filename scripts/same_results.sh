#!/usr/bin/env bash
# Do two builds of demla give the same results? Runs the same inputs with OLD and NEW and
# compares what they write, leaving out only what measures the machine (wall times, dates,
# the paths of the two work folders): `demla bound` (first failure, sequence, factor of
# safety, critical height, a chart) as JSON; `demla dem run` of the shipped DEM scenes (one
# grown by the expansion method) as run files (h5diff, every dataset and attribute but the
# wall-clock ones); `demla biaxial`'s record; and, unless --quick, the small comparison's
# report.json and a quick calibration sweep's fit. Prints one line per check and exits 1 if
# any differs.
# Renamed names (RENAMES below, old:new) are not differences: OLD is given the old spellings
# (scene keys and options, in a copy of the data folder) and what it writes is read under the
# new ones (JSON keys, run-file datasets and scene attributes) before comparing. A build that
# reads both spellings, as NEW does for one version, may be OLD as well.
# Usage: scripts/same_results.sh OLD_DEMLA NEW_DEMLA [WORK_DIR] [--quick]
set -uo pipefail
old=$(realpath "$1"); new=$(realpath "$2"); shift 2
work=${1:-/tmp/demla-same-results}; [ $# -gt 0 ] && shift
quick=0; [ "${1:-}" = "--quick" ] && quick=1
src=$(cd "$(dirname "$0")/.." && pwd)
# The contact cohesion's names before c_mu_N_per_m (JSON keys, scene keys, run-file datasets).
RENAMES="cohesion_N:c_mu_N_per_m c_mu_N:c_mu_N_per_m bond_cohesion_N:bond_c_mu_N_per_m set_cohesion_N:set_c_mu_N_per_m first_failure_c_cont_N:first_failure_c_mu_N_per_m c_cont_N:c_mu_N_per_m c_stand_N:c_stand_N_per_m c_fail_N:c_fail_N_per_m"
export RENAMES
rm -rf "$work"; mkdir -p "$work/old" "$work/new"
# Both builds read this tree's data (scenes, calibration), OLD through a copy with the old
# spellings: otherwise each finds its own source tree's.
new_data="$src/data"; old_data="$work/old-data"
cp -r "$src/data" "$old_data"
find "$old_data" -name '*.toml' -exec sed -i -E 's/\bc_mu_N_per_m\b/cohesion_N/g; s/\bbond_c_mu_N_per_m\b/bond_cohesion_N/g; s/\bset_c_mu_N_per_m\b/set_cohesion_N/g' {} +
python3 - "$old_data/calibration/demla.json" <<'EOF'
import json, sys
# The calibration record's sets and sweep sets had c_mu_N (Table III's rows, with paper_* keys,
# kept c_mu_N_per_m).
def back(v):
    if isinstance(v, dict):
        old = "tan_phi_mu" in v and not any(k.startswith("paper_") for k in v)
        return {("c_mu_N" if old and k == "c_mu_N_per_m" else k): back(x) for k, x in v.items()}
    return [back(x) for x in v] if isinstance(v, list) else v
p = sys.argv[1]
d = back(json.load(open(p)))
json.dump(d, open(p, "w"), indent=2)
EOF
export OLD_DATA="$old_data" NEW_DATA="$new_data"
fail=0
say() { printf '%-60s %s\n' "$1" "$2"; [ "$2" = same ] || fail=1; }

# JSON equal once the keys that measure the machine are dropped (python3 is on every Debian).
same_json() {
  python3 - "$1" "$2" <<'EOF'
import json, sys, re
skip = re.compile(r"(seconds|wall_time|_s_per_|per_second|_per_s$|date|_utc$|started|finished_at|host|invocations|elapsed|eta)", re.I)
import os
renamed = dict(r.split(":") for r in os.environ["RENAMES"].split())
data = (os.environ["OLD_DATA"], os.environ["NEW_DATA"])
def clean(v, path=""):
    if isinstance(v, dict):
        return {renamed.get(k, k): clean(x, path + "/" + k) for k, x in v.items() if not skip.search(k)}
    if isinstance(v, list):
        return [clean(x, path) for x in v]
    if isinstance(v, str):
        v = v.replace(data[0], data[1])
        # Messages giving a c_mu now say its unit, N/m (they said N).
        v = re.sub(r"(c_mu (?:= |down to )?[-+0-9.e]+) N\b(?!/)", r"\1 N/m", v)
        if "/old/" in v or "/new/" in v:
            return v.replace("/old/", "/X/").replace("/new/", "/X/")
    return v
a, b = (clean(json.load(open(p))) for p in sys.argv[1:3])
# A record that gained its schema key ("schema": "demla.<experiment>/1") where the OLD build
# wrote none is not a difference; a schema both write must agree.
if isinstance(a, dict) and isinstance(b, dict) and "schema" in b and "schema" not in a:
    del b["schema"]
sys.exit(0 if a == b else 1)
EOF
}

# NAME ARGS... : runs `demla ARGS` in old/NAME and new/NAME (the word @ is that folder, %
# the data folder; OLD gets the options' old names).
run_both() {
  local name=$1; shift
  for side in old new; do
    local exe=$old data=$old_data; [ $side = new ] && exe=$new data=$new_data
    local dir="$work/$side/$name"; mkdir -p "$dir"
    local args=(); for a in "$@"; do
      a=${a//@/$dir}; a=${a//%/$data}
      [ $side = old ] && [ "$a" = --c-mu-N-per-m ] && a=--cohesion-N
      args+=("$a")
    done
    (cd "$dir" && DEMLA_DATA_DIR="$data" "$exe" "${args[@]}" > "$dir/stdout" 2> "$dir/stderr"); echo $? > "$dir/rc"
  done
}

# Two run files equal but for the renamed datasets and scene attributes, compared under their
# new names (h5diff for the rest, each renamed dataset against its new path, the /scene
# attributes as h5dump text).
same_h5() {
  local a=$1 b=$2 ex=() pairs=() r o n p k
  [ -f "$a" ] && [ -f "$b" ] || return 1
  for r in $RENAMES; do
    o=${r%%:*}; n=${r##*:}
    while read -r p; do
      ex+=(--exclude-path "$p" --exclude-path "${p%/*}/$n"); pairs+=("$p" "${p%/*}/$n")
    done < <(h5ls -r "$a" | awk '{print $1}' | grep "/$o\$" || true)
  done
  h5diff -q "${ex[@]}" --exclude-attribute /scene --exclude-path /scene/toml "$a" "$b" > /dev/null 2>&1 || return 1
  for ((k = 0; k < ${#pairs[@]}; k += 2)); do
    h5diff -q "$a" "$b" "${pairs[k]}" "${pairs[k + 1]}" > /dev/null 2>&1 || return 1
  done
  # The scene: its attributes (flattened keys) and its TOML text, old names read as new.
  local sa sb sed_args=()
  for r in $RENAMES; do sed_args+=(-e "s/\b${r%%:*}\b/${r##*:}/g"); done
  sa=$({ h5dump -A -g /scene "$a"; h5dump -d /scene/toml "$a"; } | grep -v '^HDF5 ' | sed -E "${sed_args[@]}")
  sb=$({ h5dump -A -g /scene "$b"; h5dump -d /scene/toml "$b"; } | grep -v '^HDF5 ')
  [ "$sa" = "$sb" ]
}

# 1. The limit analysis.
i=0
while read -r line; do
  i=$((i + 1)); read -ra a <<< "$line"
  run_both "bound-$i" bound "${a[@]}" --json
  if cmp -s "$work/old/bound-$i/rc" "$work/new/bound-$i/rc" &&
     { [ "$(cat "$work/old/bound-$i/rc")" != 0 ] || same_json "$work/old/bound-$i/stdout" "$work/new/bound-$i/stdout"; }; then
    say "bound $line" same
  else
    say "bound $line" DIFFERS
  fi
done <<'EOF'
--phi-deg 34
--phi-deg 34 --failures 8
--phi-deg 20 --beta-deg 60 --failures 4
--phi-deg 30 --beta-deg 60 --cohesion-kPa 20 --height-m 10 --unit-weight-kN-m3 20
--phi-deg 30 --beta-deg 70 --cohesion-kPa 20 --unit-weight-kN-m3 20 --solve height
--phi-deg 25 --beta-deg 60 --kh 0.1 --failures 3
--phi-deg 0 --beta-deg 30
--chart --phi-deg 10:40:10 --beta-deg 50:90:20 --threads 1
EOF

# 2. DEM runs: the run files, h5diff'd (the wall-clock attributes left out).
for scene in settling_bed bonded_pair servo_compression staged_settle_bond biaxial_specimen; do
  run_both "dem-$scene" dem run "%/scenes/$scene.toml" --out @/out --threads 1
  f_old="$work/old/dem-$scene/out/$scene.h5"; f_new="$work/new/dem-$scene/out/$scene.h5"
  if same_h5 "$f_old" "$f_new"; then
    say "dem run $scene (h5diff)" same
  else
    say "dem run $scene (h5diff)" DIFFERS
  fi
done

# 3. One biaxial test's record.
run_both biaxial biaxial --side-m 0.06 --ed-max 0.01 --tan-phi-mu 0.5 --c-mu-N-per-m 50 --json --result @/r.json --out @/o
if same_json "$work/old/biaxial/r.json" "$work/new/biaxial/r.json"; then say "biaxial record" same; else say "biaxial record" DIFFERS; fi

if [ $quick = 0 ]; then
  # 4. The small comparison (one DEM run, a few minutes) and a quick calibration sweep.
  run_both compare compare "%/scenes/cliff-uniform-small.toml" --out @/report --threads 1 --no-figures
  if same_json "$work/old/compare/report/report.json" "$work/new/compare/report/report.json"; then
    say "compare small report.json" same
  else
    say "compare small report.json" DIFFERS
  fi
  run_both calibrate calibrate --quick --out @/cal --workers 2
  if same_json "$work/old/calibrate/cal/calibration.json" "$work/new/calibrate/cal/calibration.json"; then
    say "calibrate --quick calibration.json" same
  else
    say "calibrate --quick calibration.json" DIFFERS
  fi
fi
[ $fail = 0 ] && echo "same results" || echo "results differ (outputs in $work/old and $work/new)"
exit $fail
