#!/usr/bin/env bash
# Do the job lists demla writes run on a real Slurm, and give what the local pool gives? Starts
# a one-node Slurm on this machine (scripts/slurm_local.sh; stopped again at the end unless it
# was running already), then runs two small ensembles both ways:
#   - the small cliff's ladder, one lambda (400) and two packings (2 DEM runs, ~25 s each):
#     `demla compare --ladder` on the local pool (report A), and the same command with
#     --emit-jobs, `sbatch` of its slurm_array.sh (waiting until every task has completed), and
#     the same command again, which must find every run cached (report B);
#   - a --quick calibration sweep on a tiny specimen (27 biaxial tests, 0.04 m at 1 /s: a few
#     seconds; the paper's specimen takes minutes): `demla calibrate` on the local pool, and
#     --emit-jobs, sbatch, --collect.
# Then compares A with B (the whole report.json but what measures the machine: wall times, the
# Pareto marks they decide, the date, the host; run folders by name) and the two fits (but the
# wall times and how each was run). Prints the times and "slurm ladder: same results", or the
# differences and exits 1. Exit 77 (a skip) when not root or when Slurm cannot be installed.
# Usage: scripts/slurm_ladder.sh [WORK_DIR]   (default /tmp/demla-slurm-ladder)
# Environment: DEMLA_BIN, the demla to run (default build/release/compare/demla); DEMLA_SLURM_DIR,
# slurm_local.sh's folder (default /tmp/demla-slurm); DEMLA_SLURM_KEEP=1 leaves Slurm running.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
demla=${DEMLA_BIN:-$src/build/release/compare/demla}
work=${1:-/tmp/demla-slurm-ladder}
py=/usr/bin/python3; [ -x "$py" ] || py=python3
say() { echo "slurm ladder: $*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

[ -x "$demla" ] || { say "no demla at $demla (build it, or set DEMLA_BIN)"; exit 1; }
demla=$(realpath "$demla")
[ "$(id -u)" -eq 0 ] || { say "skipped: needs root (to start slurmd and munged)"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)
bash "$src/scripts/deps.sh" slurm-wlm munge > "$work/deps.log" 2>&1 ||
  { tail -n 5 "$work/deps.log"; say "skipped: cannot install slurm-wlm and munge"; exit 77; }

t_all=$(now)
slurm=(bash "$src/scripts/slurm_local.sh")
if "${slurm[@]}" status 2> /dev/null; then
  started=0
else
  started=1
fi
if [ "$started" = 1 ] && [ "${DEMLA_SLURM_KEEP:-0}" != 1 ]; then
  trap '"${slurm[@]}" stop' EXIT
fi
t=$(now)
conf=$("${slurm[@]}" start) || { say "Slurm did not start (scripts/slurm_local.sh start)"; exit 1; }
eval "$conf"
t_slurm=$(since "$t")

# Submits the job array DIR/slurm_array.sh (its #SBATCH lines give the range) and waits for
# it, 10 minutes at most: squeue every half second (sbatch --wait noticed the end 20-30 s
# late), then every task must be COMPLETED (slurmctld keeps the records of
# ended jobs for MinJobAge, 300 s). On failure, the tail of each task's log.
run_array() {
  local dir=$1 n id states done_n
  n=$(wc -l < "$dir/jobs.txt")
  id=$(sbatch --parsable "$dir/slurm_array.sh")
  id=${id%%;*}
  local deadline=$((SECONDS + 600))
  while [ -n "$(squeue -h -j "$id" -o %i 2> /dev/null)" ]; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      scancel "$id" || true
      say "the array $id ($n tasks, $dir) did not end in 10 minutes: cancelled"
      exit 1
    fi
    sleep 0.5
  done
  states=$(scontrol -o show job "$id" 2> /dev/null | grep -o 'JobState=[A-Z_]*' || true)
  done_n=$(grep -c '=COMPLETED$' <<< "$states" || true)
  if [ "$done_n" != "$n" ]; then
    say "the array $id in $dir: $done_n of $n tasks completed ($(sort <<< "$states" | uniq -c | tr -s ' \n' ' '));" \
        "the tasks' logs:"
    for f in "$dir"/logs/slurm-*.log; do [ -e "$f" ] && { echo "== $f"; tail -n 5 "$f"; }; done
    exit 1
  fi
}

# ---- The ladder ------------------------------------------------------------------------
ladder=(compare "$src/data/scenes/cliff-uniform-small.toml" --ladder --ladder-lambda 400 --ladder-seeds 2
        --no-ladder-settings --no-figures)
t=$(now)
"$demla" "${ladder[@]}" --out "$work/A" --workers "$(nproc)" > "$work/A.out" 2> "$work/A.err" ||
  { say "the local ladder failed:"; tail -n 20 "$work/A.err"; exit 1; }
t_local=$(since "$t")
t=$(now)
"$demla" "${ladder[@]}" --out "$work/B" --emit-jobs "$work/J" > "$work/J.out"
n_ladder=$(wc -l < "$work/J/jobs.txt")
run_array "$work/J"
"$demla" "${ladder[@]}" --out "$work/B" > "$work/B.out" 2> "$work/B.err" ||
  { say "collecting the ladder failed:"; tail -n 20 "$work/B.err"; exit 1; }
t_sbatch=$(since "$t")
# Collecting ran nothing: every run was cached.
n_cached=$(grep -c ' cached (' "$work/B.err" || true)
[ "$n_cached" = "$n_ladder" ] || { say "collecting reran DEM runs ($n_cached of $n_ladder cached)"; cat "$work/B.err"; exit 1; }

# ---- The calibration sweep -------------------------------------------------------------
sweep=(calibrate --quick --side-m 0.04 --rate-per-s 1)
t=$(now)
"$demla" "${sweep[@]}" --out "$work/cal-local" --workers "$(nproc)" --json > "$work/cal-local.json" 2> "$work/cal-local.err" ||
  { say "the local sweep failed:"; tail -n 20 "$work/cal-local.err"; exit 1; }
t_cal_local=$(since "$t")
t=$(now)
"$demla" "${sweep[@]}" --emit-jobs "$work/cal-jobs" > "$work/cal-jobs.out"
n_cal=$(wc -l < "$work/cal-jobs/jobs.txt")
run_array "$work/cal-jobs"
"$demla" calibrate --collect "$work/cal-jobs" --out "$work/cal-collected" --json > "$work/cal-slurm.json" 2> "$work/cal-slurm.err" ||
  { say "collecting the sweep failed:"; tail -n 20 "$work/cal-slurm.err"; exit 1; }
t_cal_sbatch=$(since "$t")

# ---- Same results? ---------------------------------------------------------------------
same=0
"$py" - "$work/A/report.json" "$work/B/report.json" "$work/cal-local.json" "$work/cal-slurm.json" <<'EOF' || same=1
import json, os, re, sys
# What measures the machine, or says how a result was run rather than what it is.
skip = re.compile(r"wall_time|^pareto$|^generated_utc$|^machine$")
skip_fit = {"settings", "sweep", "jobs", "command"}
def clean(v, top_skip=()):
    if isinstance(v, dict):
        return {k: (os.path.basename(x) if k == "run_dir" else clean(x)) for k, x in v.items()
                if not skip.search(k) and k not in top_skip}
    if isinstance(v, list):
        return [clean(x) for x in v]
    return v
def diff(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                print(f"  {path}/{k}: only in {'B' if k not in a else 'A'}")
            else:
                diff(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]")
    elif a != b:
        print(f"  {path}: {json.dumps(a)[:80]} != {json.dumps(b)[:80]}")
a, b, fa, fb = (json.load(open(p)) for p in sys.argv[1:5])
bad = 0
rungs = len(a.get("ladder", {}).get("rungs", []))
if rungs < 2 or len(b.get("ladder", {}).get("rungs", [])) != rungs:
    print(f"  the ladders have {rungs} and {len(b.get('ladder', {}).get('rungs', []))} rungs")
    bad = 1
ca, cb = clean(a), clean(b)
if ca != cb:
    print("  the ladder's reports differ (A local, B through Slurm):")
    diff(ca, cb)
    bad = 1
ga, gb = clean(fa, skip_fit), clean(fb, skip_fit)
if ga != gb:
    print("  the calibration fits differ (local, through Slurm):")
    diff(ga, gb)
    bad = 1
sys.exit(bad)
EOF

say "Slurm started in ${t_slurm} s ($([ "$started" = 1 ] && echo "by this script" || echo "was running"))"
say "ladder ($n_ladder DEM runs): local pool ${t_local} s, through Slurm ${t_sbatch} s (emit, sbatch, collect)"
say "calibration sweep ($n_cal tests): local pool ${t_cal_local} s, through Slurm ${t_cal_sbatch} s"
say "total $(since "$t_all") s"
if [ "$same" = 0 ]; then
  say "same results"
else
  say "the results differ (reports in $work: A/report.json, B/report.json, cal-local.json, cal-slurm.json)"
  exit 1
fi
