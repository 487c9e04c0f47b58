#!/usr/bin/env bash
# Peer benchmark: the same scene in demla and in LAMMPS (Debian `lammps`, 29 Sep 2021).
#
#   bash bench/peer_lammps.sh [BUILD_DIR]        (from the repository root; default build/release)
#
# A dense gravity-settled bed of 20 000 unbonded discs, radii uniform in [r, 3r], in three fixed
# frictionless walls. demla settles it once (cached under out/peer_lammps/) and writes the LAMMPS
# data file and parameters, so both codes start from the SAME configuration (positions, at rest,
# no contact history) with the same kn = kt, friction, masses (checked), dt, step count, Verlet
# skin, neighbour check every step, no damping; pair gran/hooke/history in 2D, walls as
# fix wall/gran hooke/history. Then demla alone runs the bed with bonds, local damping and free
# rotation switched on one at a time (LAMMPS also runs free rotation: fix nve/sphere disc).
#
# Prints the variants' ns/particle-step, the relative cost of each component, the 2-thread
# speed-up of demla, the peak memory per disc of a whole demla process at 1e6 discs, a physics
# cross-check of aggregates, and as its LAST line:
#   demla_ns_per_particle_step=X lammps_ns_per_particle_step=Y ratio=R      (R = Y / X, 1 thread)
# Every timing is the best of PEER_REPEAT rounds (default 3; the machine may be shared), the
# rounds interleave the two codes so that a load change hits both; the load average is printed.
# Environment: PEER_STEPS (default 2000), PEER_REPEAT (3), PEER_BIG_N (1000000), PEER_NO_BUILD
# (1: use BUILD_DIR/bench/demla_bench_peer as it is, e.g. a base binary kept aside).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build_dir=${1:-build/release}
out=out/peer_lammps
steps=${PEER_STEPS:-2000}
repeat=${PEER_REPEAT:-3}
n=20000
big_n=${PEER_BIG_N:-1000000}
big_steps=100
mkdir -p "$out"
tmp=$(mktemp -d "$root/$out/run.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

say() { printf 'peer_lammps: %s\n' "$*" >&2; }
die() { say "ERROR: $*"; exit 1; }
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }
# kv KEY LINE: the value of KEY=value in a RESULT line
kv() { sed -n "s/.*[ ]$1=\([^ ]*\).*/\1/p" <<<" $2"; }
calc() { awk "BEGIN { printf \"$1\n\", $2 }"; }

# ---- 1. LAMMPS (Debian package) and GNU time, installed if missing.
if ! command -v lmp >/dev/null 2>&1; then
  say "lmp not found: installing the Debian package lammps"
  bash scripts/deps.sh lammps
fi
command -v lmp >/dev/null 2>&1 || die "lmp still not found after installing lammps"
if [ ! -x /usr/bin/time ]; then
  say "/usr/bin/time not found: installing the Debian package time"
  bash scripts/deps.sh time || say "could not install time: peak memory from VmHWM only"
fi

# ---- 2. Build the demla driver (configure the build dir if needed; PEER_NO_BUILD=1: neither).
if [ "${PEER_NO_BUILD:-0}" != 1 ] && [ ! -f "$build_dir/CMakeCache.txt" ]; then
  if [ "$build_dir" = build/release ]; then
    say "configuring $build_dir (cmake --preset release)"
    cmake --preset release >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log" >&2; die "configure failed"; }
  else
    say "configuring $build_dir (Release)"
    cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >"$tmp/configure.log" 2>&1 ||
      { cat "$tmp/configure.log" >&2; die "configure failed"; }
  fi
fi
if [ -f "$build_dir/CMakeCache.txt" ]; then
  build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build_dir/CMakeCache.txt")
  [ "$build_type" = Release ] || say "WARNING: $build_dir has CMAKE_BUILD_TYPE='$build_type', not Release"
fi
if [ "${PEER_NO_BUILD:-0}" = 1 ]; then  # a copied binary (e.g. a base build kept aside): used as it is
  say "PEER_NO_BUILD=1: using $build_dir/bench/demla_bench_peer as it is"
else
  say "building demla_bench_peer in $build_dir"
  cmake --build "$build_dir" -j2 --target demla_bench_peer >"$tmp/build.log" 2>&1 ||
    { tail -40 "$tmp/build.log" >&2; die "build of demla_bench_peer failed"; }
fi
peer="$build_dir/bench/demla_bench_peer"
[ -x "$peer" ] || die "$peer not built"

echo "== demla vs LAMMPS peer benchmark"
echo "machine: $(nproc) cores; load average at start: $(loadavg)"
echo "LAMMPS: $(lmp -h | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -1) (Debian lmp, serial: 1 MPI task, OMP_NUM_THREADS=1)"

# ---- 3. The bed (settled once, cached), its LAMMPS data file and parameters.
"$peer" bed --n "$n" --out "$out" >"$tmp/bed.log" || { cat "$tmp/bed.log" >&2; die "bed failed"; }
grep -v '^RESULT' "$tmp/bed.log"
bedres=$(grep '^RESULT' "$tmp/bed.log")
echo "scene: $n discs, r in [1, 3] mm, kn = kt = 1e6 N/m, mu = 0.5, density 2650 kg/m^3 (x 1 m thickness), g = 9.81,"
echo "       3 fixed frictionless walls, no damping, positions at rest, no contact history; $steps steps of dt = $(kv dt "$bedres") s"

# ---- 4. LAMMPS runs (aggregates printed at the last step; Loop time for speed).
lammps_omp=no
lmp -h | grep -q 'gran/hooke/history/omp' && lammps_omp=yes
run_lammps() {  # run_lammps ROTATION LOG [extra lmp args]
  local rot=$1 log=$2
  shift 2
  (cd "$out" && OMP_NUM_THREADS=1 lmp -nocite -screen none -log "$log" "$@" -in "$root/bench/lammps/in.peer" \
    -var params params.lmp -var data bed.data -var steps "$steps" -var rotation "$rot") ||
    { tail -20 "$log" >&2; die "LAMMPS failed (log $log)"; }
}
# ns/particle-step of a LAMMPS log: Loop time minus its Output section (the aggregates of the
# last step, which demla computes outside its timed loop).
lammps_ns() {
  local log=$1 loop outp
  loop=$(sed -n 's/^Loop time of \([0-9.e+-]*\) on.*/\1/p' "$log")
  outp=$(awk '$1 == "Output" { print $5 }' "$log")
  [ -n "$loop" ] || die "no Loop time in $log"
  calc "%.3f" "($loop - ${outp:-0}) * 1e9 / ($steps * $n)"
}
# The same scaled by LAMMPS's "% CPU use" of the loop: the CPU time it actually got.
lammps_cpu_ns() {
  local cpu
  cpu=$(sed -n 's/^\([0-9.]*\)% CPU use.*/\1/p' "$1")
  calc "%.3f" "$(lammps_ns "$1") * ${cpu:-100} / 100"
}
# The last thermo row (step = steps): step mmin mmax ke kerot nc fnsum fssum fres msd
lammps_row() { awk -v s="$steps" '$1 == s && NF == 10 { row = $0 } END { print row }' "$1"; }

best() { printf '%s\n' "$@" | sort -g | head -1; }
declare -A t c
variants=(base bonds damping rotation)
for r in $(seq 1 "$repeat"); do
  say "round $r/$repeat (load $(loadavg))"
  run_lammps 0 "$tmp/lmp_base_$r.log"
  t[lmp_base]+=" $(lammps_ns "$tmp/lmp_base_$r.log")"
  c[lmp_base]+=" $(lammps_cpu_ns "$tmp/lmp_base_$r.log")"
  for v in "${variants[@]}"; do
    line=$("$peer" time --dir "$out" --n "$n" --variant "$v" --threads 1 --steps "$steps" --repeat 1 | grep '^RESULT')
    t[demla_$v]+=" $(kv ns_per_particle_step "$line")"
    c[demla_$v]+=" $(kv cpu_ns_per_particle_step "$line")"
    if [ "$r" = 1 ]; then printf '%s\n' "$line" >"$tmp/demla_$v.res"; fi
  done
  line=$("$peer" time --dir "$out" --n "$n" --variant base --threads 2 --steps "$steps" --repeat 1 | grep '^RESULT')
  t[demla_base_2]+=" $(kv ns_per_particle_step "$line")"
  c[demla_base_2]+=" $(kv cpu_ns_per_particle_step "$line")"
  if [ "$r" = 1 ]; then printf '%s\n' "$line" >"$tmp/demla_base_2.res"; fi
  run_lammps 1 "$tmp/lmp_rotation_$r.log"
  t[lmp_rotation]+=" $(lammps_ns "$tmp/lmp_rotation_$r.log")"
  c[lmp_rotation]+=" $(lammps_cpu_ns "$tmp/lmp_rotation_$r.log")"
  if [ "$lammps_omp" = yes ]; then
    run_lammps 0 "$tmp/lmp_omp_$r.log" -sf omp -pk omp 1
    t[lmp_omp]+=" $(lammps_ns "$tmp/lmp_omp_$r.log")"
    c[lmp_omp]+=" $(lammps_cpu_ns "$tmp/lmp_omp_$r.log")"
  fi
done
echo "load average after the timings: $(loadavg)"

# ---- 5. Mass check (LAMMPS log of round 1 against demla's masses).
log1="$tmp/lmp_base_1.log"
m_read=$(sed -n 's/^lammps_mass_after_read_data_kg=//p' "$log1")
m_lmp=$(sed -n 's/^lammps_mass_total_kg=//p' "$log1")
row0=$(awk '$1 == 0 && NF == 10 { print; exit }' "$log1")
m_dem=$(kv mass_total "$bedres")
echo
echo "== masses (kg per m of thickness; 2D disc: rho pi r^2 x 1 m)"
echo "demla total $m_dem; LAMMPS after read_data $m_read (a SPHERE's 4/3 pi r^3 rho: $(calc %.0f "$m_dem / $m_read")x lighter),"
echo "LAMMPS after 'set density/disc $(sed -n 's/^variable rho_area string //p' "$out/params.lmp")' $m_lmp (relative difference $(calc %.1e "($m_lmp - $m_dem) / $m_dem"));"
echo "min/max disc mass: demla $(kv mass_min "$bedres") / $(kv mass_max "$bedres"), LAMMPS $(awk '{ print $2 " / " $3 }' <<<"$row0")"
awk -v a="$m_lmp" -v b="$m_dem" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d; exit !(d < 1e-12) }' ||
  die "LAMMPS and demla masses differ: the comparison would not be like for like"

# ---- 6. Speed table.
b1=$(best ${t[demla_base]})
b2=$(best ${t[demla_base_2]})
lb=$(best ${t[lmp_base]})
lr=$(best ${t[lmp_rotation]})
echo
echo "== speed: ns per particle-step, $steps steps, 1 thread unless noted; best of $repeat rounds of wall time (all"
echo "   rounds in brackets); 'CPU' = best CPU time the process got (all threads), shown because the machine is shared"
echo "   'rebuilds' = neighbour-list rebuilds in the run (the variants move differently: a bonded bed barely moves)"
printf '%-44s %8s %8s %9s %8s   %s\n' "variant" "wall" "CPU" "vs base" "rebuilds" "rounds (wall)"
rebuilds_of() {  # rebuilds_of KEY: from round 1
  case $1 in
    lmp_*) sed -n 's/^Neighbor list builds = //p' "$tmp/${1}_1.log" ;;
    *) kv rebuilds "$(cat "$tmp/$1.res")" ;;
  esac
}
row() {  # row LABEL KEY [BASEKEY]
  local bv cv rel=""
  bv=$(best ${t[$2]})
  cv=$(best ${c[$2]})
  [ -n "${3:-}" ] && rel=$(calc %+.1f%% "($bv - $(best ${t[$3]})) / $(best ${t[$3]}) * 100")
  printf '%-44s %8.2f %8.2f %9s %8s   [%s ]\n' "$1" "$bv" "$cv" "$rel" "$(rebuilds_of "$2")" "${t[$2]}"
}
row "demla base (gravity+walls+friction)" demla_base demla_base
row "demla + bonds (DF, every initial contact)" demla_bonds demla_base
row "demla + local damping (alpha 0.05)" demla_damping demla_base
row "demla + free rotation" demla_rotation demla_base
row "demla base, 2 threads" demla_base_2
row "LAMMPS base (fix nve: rotation locked)" lmp_base lmp_base
row "LAMMPS + free rotation (fix nve/sphere disc)" lmp_rotation lmp_base
if [ "$lammps_omp" = yes ]; then
  row "LAMMPS base, -sf omp -pk omp 1" lmp_omp lmp_base
else
  echo "(the OPENMP package is not in this lmp build: no -sf omp line; the ratio uses plain serial LAMMPS either way)"
fi
echo "bonds variant: $(kv bonds "$(cat "$tmp/demla_bonds.res")") bonds, $(kv bonds_broken "$(cat "$tmp/demla_bonds.res")") broken during the run"
echo "one demla neighbour rebuild costs $(kv rebuild_ns_per_particle "$(cat "$tmp/demla_base.res")") ns per disc (base state, best of 3), i.e. $(calc %.1f "$(kv rebuild_ns_per_particle "$(cat "$tmp/demla_base.res")") * $(kv rebuilds "$(cat "$tmp/demla_base.res")") / $steps") ns/particle-step of the base run"
echo "LAMMPS timing breakdown (base, round 1): $(awk '$1 ~ /^(Pair|Neigh|Modify|Output)$/ && $2 == "|" { printf "%s %s%% ", $1, $NF }' "$log1")"
echo "demla 2-thread speed-up (base scene, same run): $(calc %.2f "$b1 / $b2") (OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-default})"
echo "speed ratio LAMMPS / demla (1 thread, wall): base $(calc %.2f "$lb / $b1"), free rotation $(calc %.2f "$lr / $(best ${t[demla_rotation]})"); on CPU time: base $(calc %.2f "$(best ${c[lmp_base]}) / $(best ${c[demla_base]})")"

# ---- 7. Physics cross-check: aggregates after the same steps from the same start.
echo
echo "== physics cross-check after $steps steps (same start, same dt; not bit-equal: different summation order)"
cross() {  # cross LABEL DEMLA_RES LAMMPS_LOG
  local d=$1 l=$2 row
  row=$(lammps_row "$l")
  [ -n "$row" ] || die "no final thermo row in $l"
  local rb
  rb=$(sed -n 's/^Neighbor list builds = //p' "$l")
  awk -v row="$row" -v res="$d" -v rb="$rb" -v n="$n" '
    function get(k,   m) { if (match(" " res, " " k "=[^ ]*")) { m = substr(" " res, RSTART + length(k) + 2, RLENGTH - length(k) - 2); return m + 0 } return 0 }
    function line(name, a, b) {
      rel = (b != 0) ? (a - b) / b : (a == b ? 0 : 1)
      printf "  %-38s %16.9g %16.9g %+11.2e\n", name, a, b, rel
    }
    BEGIN {
      split(row, f, " ")
      printf "  %-38s %16s %16s %11s\n", "aggregate", "demla", "LAMMPS", "rel. diff"
      line("kinetic energy, translational (J/m)", get("ke"), f[4])
      line("kinetic energy, rotational (J/m)", get("ke_rot"), f[5])
      line("touching disc-disc contacts", get("contacts"), f[6] / 2)
      line("mean normal contact force (N/m)", get("fn_mean"), f[7] / (f[6] / 2))
      line("mean |shear contact force| (N/m)", get("fs_mean"), f[8] / (f[6] / 2))
      line("mean |resultant force| per disc (N/m)", get("fres_mean"), f[9])
      line("RMS displacement from the start (m)", sqrt(get("msd")), sqrt(f[10]))
      line("neighbour-list rebuilds", get("rebuilds"), rb)
    }'
}
echo "rotation locked (demla base / LAMMPS fix nve):"
cross "$(cat "$tmp/demla_base.res")" "$tmp/lmp_base_1.log"
echo "free rotation (demla + free rotation / LAMMPS fix nve/sphere disc):"
cross "$(cat "$tmp/demla_rotation.res")" "$tmp/lmp_rotation_1.log"
two=$(cat "$tmp/demla_base_2.res")
one=$(cat "$tmp/demla_base.res")
same=yes
for k in ke contacts fn_mean fs_mean fres_mean msd; do [ "$(kv $k "$one")" = "$(kv $k "$two")" ] || same=no; done
echo "demla 1 vs 2 threads, same aggregates (to 9 digits): $same"

# ---- 8. Peak memory of a whole demla process at 1e6 discs.
echo
echo "== memory: one whole process builds the $big_n-disc state (the bed tiled side by side) and runs $big_steps steps"
mem_run() {  # mem_run LOG [env ...]: prints max RSS kB (GNU time, else VmHWM at exit)
  local log=$1
  shift
  if [ -x /usr/bin/time ]; then
    env "$@" /usr/bin/time -v "$peer" memory --dir "$out" --bed-n "$n" --n "$big_n" --steps "$big_steps" >"$log" 2>&1 ||
      { cat "$log" >&2; die "memory run failed"; }
    sed -n 's/^[[:space:]]*Maximum resident set size (kbytes): //p' "$log"
  else
    env "$@" "$peer" memory --dir "$out" --bed-n "$n" --n "$big_n" --steps "$big_steps" >"$log" 2>&1 ||
      { cat "$log" >&2; die "memory run failed"; }
    kv hwm_kb "$(grep '^RESULT' "$log")"
  fi
}
if [ -x /usr/bin/time ]; then
  base_kb=$(/usr/bin/time -v "$peer" baseline 2>&1 | sed -n 's/^[[:space:]]*Maximum resident set size (kbytes): //p')
  how="GNU time 'Maximum resident set size'"
else
  base_kb=$(kv hwm_kb "$("$peer" baseline | grep '^RESULT')")
  how="VmHWM at exit"
fi
peak_kb=$(mem_run "$tmp/mem.log")
grep '^memory:' "$tmp/mem.log"
peak_b=$(calc %.1f "$peak_kb * 1024 / $big_n")
echo "baseline: the same binary doing nothing peaks at $(calc %.1f "$base_kb / 1024") MB ($(calc %.1f "$base_kb * 1024 / $big_n") B per disc at $big_n)"
echo "peak memory ($how, whole process, default glibc malloc): $(calc %.1f "$peak_kb / 1024") MB = $peak_b bytes per disc ($(calc %.1f "($peak_kb - $base_kb) * 1024 / $big_n") B above the empty process)"
peak2_kb=$(mem_run "$tmp/mem2.log" MALLOC_MMAP_THRESHOLD_=131072)
echo "for information, with MALLOC_MMAP_THRESHOLD_=131072 (large arrays go back to the OS when freed): $(calc %.1f "$peak2_kb * 1024 / $big_n") bytes per disc"

# ---- 9. Targets and the last line.
sp=$(calc %.2f "$b1 / $b2")
ratio=$(calc %.2f "$lb / $b1")
verdict() { awk "BEGIN { exit !($1) }" && echo met || echo "NOT met"; }
echo
echo "== targets (load average now $(loadavg))"
echo "ratio LAMMPS/demla >= 3:       $ratio ($(verdict "$ratio >= 3"))"
echo "2-thread speed-up >= 1.7:      $sp ($(verdict "$sp >= 1.7"))"
echo "peak bytes/disc at $big_n <= 300: $peak_b ($(verdict "$peak_b <= 300"))"
echo "demla_ns_per_particle_step=$b1 lammps_ns_per_particle_step=$lb ratio=$ratio"
