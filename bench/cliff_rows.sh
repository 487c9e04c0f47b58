#!/usr/bin/env bash
# The speed figures of issue 26, each next to the results it gave:
#
#   bash bench/cliff_rows.sh [BUILD_DIR] [BASE_BUILD_DIR]     (from the repository root)
#
#  1. The cliff rows: `demla cliff` (--json --no-figures) on the small scene
#     (data/scenes/cliff-uniform-small.toml) and at lambda = 200 (data/scenes/cliff-uniform.toml
#     --set cliff.lambda=200), five failures, timed whole (/usr/bin/time: wall, max RSS); printed
#     with the run's phases (preparation, per failure bracket and follow, from cliff.json) and
#     each failure's c/(gamma H) [bracket] and L/H. With BASE_BUILD_DIR, each row runs with the
#     base binary and with this one alternately (same load for both), printing the speed-up
#     base / new and whether the failures (steps, c, L/H, discs) are the same to the last digit.
#  2. The bonded bed's 2-thread speed-up: the peer bed with every contact bonded
#     (demla_bench_peer time --variant bonds), 1 and 2 threads alternately, best of ROWS_REPEAT.
#  3. The peer bed against LAMMPS (bench/peer_lammps.sh BUILD_DIR: both codes in one run; its
#     ratio, 2-thread speed-up and bytes per disc at 1e6 discs), for each build given.
# Environment: ROWS_THREADS (1: the cliff rows' threads), ROWS_REPEAT (3), ROWS_SCENES ("small
# 200"), ROWS_PEER (1; 0 skips part 3), PEER_* as bench/peer_lammps.sh. Benchmarks, not tests:
# on a shared machine the load average is printed and the ratios of one run are what count.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${1:-build/release}
base=${2:-}
threads=${ROWS_THREADS:-1}
repeat=${ROWS_REPEAT:-3}
scenes=${ROWS_SCENES-small 200}  # empty: no cliff row
out=out/cliff_rows
mkdir -p "$out"
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }
say() { printf 'cliff_rows: %s\n' "$*" >&2; }
for b in "$build" $base; do
  [ -x "$b/compare/demla" ] || { say "no $b/compare/demla: build it first"; exit 1; }
done

echo "== issue 26 benchmark rows ($(date -u +%FT%TZ), $(nproc) cores, load average $(loadavg))"
echo "build: $build ($(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?'))${base:+; base: $base}"

# ---- 1. The cliff rows.
# row_run LABEL BUILD SCENE: one `demla cliff` run into $out/LABEL; prints "wall_s rss_kB".
row_run() {
  local label=$1 b=$2 scene=$3 dir="$out/$1"
  local args=()
  case $scene in
    small) args=(data/scenes/cliff-uniform-small.toml) ;;
    200) args=(data/scenes/cliff-uniform.toml --set cliff.lambda=200) ;;
    *) args=(data/scenes/cliff-uniform.toml --set "cliff.lambda=$scene") ;;
  esac
  rm -rf "$dir"
  /usr/bin/time -f '%e %M %U %S' -o "$dir.time" "$b/compare/demla" cliff "${args[@]}" --out "$dir" --json --no-figures \
    --force --failures 5 --threads "$threads" >"$dir.json" 2>"$dir.log" ||
    { tail -5 "$dir.log" >&2; say "demla cliff failed ($label)"; exit 1; }
  awk '{ printf "%s %s %.2f\n", $1, $2, $3 + $4 }' "$dir.time"  # wall s, max RSS kB, CPU s
}
# row_print LABEL WALL RSS CPU: the run's figures from its cliff.json (the last round's).
row_print() {
  python3 - "$out/$1/cliff.json" "$2" "$3" "$4" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1])); wall = float(sys.argv[2]); rss = int(sys.argv[3]); cpu = float(sys.argv[4])
w = j.get('weathering', {}); fs = j.get('failures', [])
prep = sum(s.get('steps', 0) for s in j['stages'])
wt = w.get('wall_time_s', 0.0)
print(f"  {j['particles']} discs, lambda {j['lambda']:g}: {wall:.1f} s wall, {cpu:.1f} s CPU (max RSS {rss / 1024:.1f} MB); "
      f"last round: preparation {prep} steps in about {j['wall_time_s'] - wt:.1f} s, weathering {w.get('dem_steps', 0)} steps in {wt:.1f} s")
for f in fs:
    lo = f.get('onset_bracket', {}).get('c_over_gammaH', [float('nan')])[0]
    print(f"    failure {f['index']}: c/(gamma H) {f['c_over_gammaH']:.4f} [{lo:.4f}, {f['c_over_gammaH']:.4f}]"
          f"  L/H {f['L_over_H']:.3f}  {f.get('kind', '')}  bracket {f['lowering_steps']}+{f['bisections']} trials "
          f"{f['wall_time_bracket_s']:.1f} s, follow {f['follow_steps'] + f['quiet_steps']} steps {f['wall_time_follow_s']:.1f} s")
EOF
}
# row_same A B: the failures of two runs equal but for their wall times.
row_same() {
  python3 - "$out/$1/cliff.json" "$out/$2/cliff.json" <<'EOF'
import json, sys
# Each failure's fields that both records have (a newer record adds fields, e.g. kind_rule),
# wall times aside; the stage steps; the weathering's steps.
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def key(j, other):
    fa = j.get('failures', [])
    fo = other.get('failures', [])
    fs = [{k: v for k, v in f.items() if not k.startswith('wall_time') and (i >= len(fo) or k in fo[i])}
          for i, f in enumerate(fa)]
    return fs, [s.get('steps') for s in j['stages']], j.get('weathering', {}).get('dem_steps')
print('yes' if key(a, b) == key(b, a) else 'NO')
EOF
}
for sc in $scenes; do
  echo
  if [ "$sc" = small ]; then label="small scene (lambda 400)"; else label="lambda = $sc"; fi
  echo "-- cliff row: $label, $threads thread(s), five failures"
  if [ -z "$base" ]; then
    wm=$(row_run "new-$sc" "$build" "$sc")
    read -r w m cp <<<"$wm"
    row_print "new-$sc" "$w" "$m" "$cp"
  else
    # base, new, base, new ... (ROWS_REPEAT / 2 rounded up pairs at most 2: a row is minutes long)
    pairs=$(( repeat > 1 ? 2 : 1 ))
    bw=() nw=() bc=() nc=()
    for r in $(seq 1 "$pairs"); do
      say "row $sc round $r/$pairs (load $(loadavg))"
      wm=$(row_run "base-$sc" "$base" "$sc")
      read -r w bm cp <<<"$wm"
      bw+=("$w")
      bc+=("$cp")
      wm=$(row_run "new-$sc" "$build" "$sc")
      read -r w nm cp <<<"$wm"
      nw+=("$w")
      nc+=("$cp")
    done
    bb=$(printf '%s\n' "${bw[@]}" | sort -g | head -1)
    nb=$(printf '%s\n' "${nw[@]}" | sort -g | head -1)
    bcb=$(printf '%s\n' "${bc[@]}" | sort -g | head -1)
    ncb=$(printf '%s\n' "${nc[@]}" | sort -g | head -1)
    echo " base ($base), best of ${#bw[@]} [wall ${bw[*]} s; CPU ${bc[*]} s]:"
    row_print "base-$sc" "$bb" "$bm" "$bcb"
    echo " new ($build), best of ${#nw[@]} [wall ${nw[*]} s; CPU ${nc[*]} s]:"
    row_print "new-$sc" "$nb" "$nm" "$ncb"
    echo " speed-up base / new: wall $(awk "BEGIN { printf \"%.2f\", $bb / $nb }"), CPU $(awk "BEGIN { printf \"%.2f\", $bcb / $ncb }"); same failures, steps and bracket to the last digit: $(row_same "base-$sc" "new-$sc")"
  fi
done

# ---- 2. The bonded bed's 2-thread speed-up (the peer bed, every contact bonded).
peer="$build/bench/demla_bench_peer"
if [ -x "$peer" ]; then
  echo
  mkdir -p out/peer_lammps
  "$peer" bed --n 20000 --out out/peer_lammps >/dev/null
  bonded() {  # bonded BUILD THREADS: ns per particle-step
    "$1/bench/demla_bench_peer" time --dir out/peer_lammps --n 20000 --variant bonds --threads "$2" --steps 2000 --repeat 1 |
      sed -n 's/.* ns_per_particle_step=\([^ ]*\).*/\1/p'
  }
  for b in "$build" $base; do
    one=() two=()
    for r in $(seq 1 "$repeat"); do
      one+=("$(bonded "$b" 1)")
      two+=("$(bonded "$b" 2)")
    done
    o=$(printf '%s\n' "${one[@]}" | sort -g | head -1)
    t=$(printf '%s\n' "${two[@]}" | sort -g | head -1)
    echo "-- bonded bed (20 000 discs, every contact bonded, DF), $b: 1 thread $o ns/particle-step [${one[*]}], 2 threads $t [${two[*]}]; 2-thread speed-up $(awk "BEGIN { printf \"%.2f\", $o / $t }") (target >= 1.8; load $(loadavg))"
  done
fi

# ---- 3. The peer bed against LAMMPS, both in one run (per build).
if [ "${ROWS_PEER:-1}" != 0 ]; then
  for b in "$build" $base; do
    echo
    echo "-- peer bed against LAMMPS (bash bench/peer_lammps.sh $b)"
    nb=0
    [ -f "$b/CMakeCache.txt" ] || nb=1  # a binary kept aside: used as it is
    PEER_NO_BUILD=$nb bash bench/peer_lammps.sh "$b" 2>/dev/null | grep -E '^(machine|load average|demla base|LAMMPS base|demla 2-thread|speed ratio|peak memory|ratio LAMMPS|demla_ns)'
    echo "(target: ratio >= 6; the issue's landed figure 4.60)"
  done
fi
