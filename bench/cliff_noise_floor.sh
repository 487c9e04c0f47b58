#!/usr/bin/env bash
# How far the cliff's failures move when an input moves by a rounding error, and whether a
# candidate setting (a saving that changes the trajectory) moves them farther than that:
#
#   bash bench/cliff_noise_floor.sh [BUILD_DIR]      (from the repository root)
#
# For each scene and seed: the reference run (`demla cliff`, five failures, one thread), one run
# per relative perturbation eps of cliff.bond_cohesion_factor (10 -> 10 (1 + eps): every bond's
# c and every trial's c scaled by 1 + eps, nothing else), and, with FLOOR_CANDIDATE, one run
# with the candidate's settings. Printed per failure: the reference's c/(gamma H) and L/H, the
# largest change of either over the perturbed runs (the noise floor), the candidate's change,
# and whether the candidate lies within the floor and within the bracket tolerance (1 %), with
# each run's wall time and DEM steps. Then, pooled over the packings per failure, the perturbed
# runs' and the candidate's deviations from their packing's reference (RMS and mean; c relative,
# L/H absolute): the candidate is within the floor when its RMS is at most the floor's and its
# mean shift at most two standard errors of the floor (RMS / sqrt(number of candidate runs)).
# Results and their reading: docs/measurements/cliff.md, "The noise floor".
#
# Environment: FLOOR_SCENES ("small 200": cliff-uniform-small.toml, cliff-uniform.toml at that
# lambda), FLOOR_SEEDS ("1 2 3"), FLOOR_EPS ("1e-12 -1e-12 1e-15"), FLOOR_CANDIDATE (demla
# arguments, e.g. "--set weathering.settle_crossings=5"; empty: none), FLOOR_TAG (cand: the name
# of the candidate's run directories, one per candidate), FLOOR_JOBS (2 runs at a
# time), FLOOR_OUT (out/noise_floor). A run whose cliff.json is there already is reused
# (FLOOR_FRESH=1 runs all again). Wall times of runs made two at a time share the machine: the
# candidate's speed-up is read from the DEM steps too, which do not depend on the machine.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${1:-build/release}
scenes=${FLOOR_SCENES-small 200}
seeds=${FLOOR_SEEDS-1 2 3}
epss=${FLOOR_EPS-1e-12 -1e-12 1e-15}
cand=${FLOOR_CANDIDATE-}
cand_tag=${FLOOR_TAG:-cand}  # the candidate runs' directories: SCENE-sSEED-TAG
jobs_max=${FLOOR_JOBS:-2}
out=${FLOOR_OUT:-out/noise_floor}
demla=$build/compare/demla
[ -x "$demla" ] || { echo "cliff_noise_floor: no $demla: build it first" >&2; exit 1; }
mkdir -p "$out"

echo "== cliff noise floor ($(date -u +%FT%TZ), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
echo "build: $build ($(git rev-parse --short HEAD 2>/dev/null || echo '?')); perturbations: $epss; candidate: ${cand:-none}"

scene_args() {  # scene_args SCENE SEED
  case $1 in
    small) echo "data/scenes/cliff-uniform-small.toml --set cliff.seed=$2" ;;
    *) echo "data/scenes/cliff-uniform.toml --set cliff.lambda=$1 --set cliff.seed=$2" ;;
  esac
}
factor_of() {  # the scene's bond_cohesion_factor scaled by 1 + eps, printed to 17 digits
  local f
  f=$(sed -n 's/^bond_cohesion_factor *= *\([0-9.eE+-]*\).*/\1/p' "$1" | head -1)
  python3 -c "import sys; print(repr(float(sys.argv[1]) * (1 + float(sys.argv[2]))))" "${f:-10.0}" "$2"
}
launch() {  # launch DIR ARGS...: one run in the background, at most jobs_max at a time
  local dir=$1; shift
  if [ -z "${FLOOR_FRESH:-}" ] && [ -f "$dir/cliff.json" ]; then return; fi
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do sleep 1; done
  rm -rf "$dir"
  ( /usr/bin/time -f '%e' -o "$dir.time" "$demla" --quiet cliff "$@" --out "$dir" --json --no-figures --force \
      --failures 5 --threads 1 >"$dir.json" 2>"$dir.log" || echo "cliff_noise_floor: run $dir failed (see $dir.log)" >&2 ) &
}

for sc in $scenes; do
  for seed in $seeds; do
    read -r -a a <<<"$(scene_args "$sc" "$seed")"
    toml=${a[0]}
    tag=$out/$sc-s$seed
    launch "$tag-ref" "${a[@]}"
    for e in $epss; do launch "$tag-eps$e" "${a[@]}" --set "cliff.bond_cohesion_factor=$(factor_of "$toml" "$e")"; done
    if [ -n "$cand" ]; then read -r -a c <<<"$cand"; launch "$tag-$cand_tag" "${a[@]}" "${c[@]}"; fi
  done
done
wait

python3 - "$out" "$scenes" "$seeds" "$epss" "${cand:+1}" "$cand_tag" <<'EOF'
import json, math, os, sys
out, scenes, seeds, epss, has_cand = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split(), sys.argv[5] == '1'
cand_tag = sys.argv[6]
tol = 0.01
def load(d):
    p = os.path.join(d, 'cliff.json')
    if not os.path.exists(p): return None
    j = json.load(open(p))
    t = float(open(d + '.time').read().split()[0]) if os.path.exists(d + '.time') else float('nan')
    steps = sum(s.get('steps', 0) for s in j['stages']) + j.get('weathering', {}).get('dem_steps', 0)
    return [(f['c_over_gammaH'], f['L_over_H']) for f in j.get('failures', [])], t, steps
rel = lambda a, b: abs(a - b) / abs(b)
rms = lambda xs: math.sqrt(sum(x * x for x in xs) / len(xs)) if xs else float('nan')
mean = lambda xs: sum(xs) / len(xs) if xs else float('nan')
floor_ok = []  # per failure of a reference: (k, all perturbed runs within 1 %)
cand_ok = []   # per failure the candidate has too: (k, within the per-packing floor, within 1 %)
pooled = {}  # (scene, k) -> (perturbed deviations, candidate deviations), each (dc/c signed, dL/H signed)
for sc in scenes:
    for seed in seeds:
        tag = os.path.join(out, f'{sc}-s{seed}')
        ref = load(tag + '-ref')
        if ref is None: print(f'{sc} seed {seed}: no reference run'); continue
        perts = [p for p in (load(f'{tag}-eps{e}') for e in epss) if p is not None]
        cand = load(tag + '-' + cand_tag) if has_cand else None
        print(f'-- {sc}, seed {seed}: reference {len(ref[0])} failures, {ref[1]:.1f} s, {ref[2]} DEM steps; {len(perts)} perturbed runs'
              + (f'; candidate {len(cand[0])} failures, {cand[1]:.1f} s, {cand[2]} steps (steps ratio {ref[2] / cand[2]:.2f})' if cand else ''))
        print('   k   c/(gamma H)  L/H     | floor: max dc/c  max dL/H  within 1 % | candidate: dc/c   dL/H    in floor  within 1 %')
        for k, (c, L) in enumerate(ref[0]):
            pk = [p[0][k] for p in perts if len(p[0]) > k]
            pooled.setdefault((sc, k), ([], []))[0].extend(((x[0] - c) / c, x[1] - L) for x in pk)
            fc = max((rel(x[0], c) for x in pk), default=float('nan'))
            fl = max((abs(x[1] - L) for x in pk), default=float('nan'))
            missing = len(pk) < len(perts)
            floor_ok.append((k, fc <= tol and not missing))
            line = f'   {k + 1}   {c:.5f}      {L:.3f}   |        {fc:7.2%}  {fl:7.3f}   {"yes" if fc <= tol and not missing else "NO "}'
            line += ' (a perturbed run has no such failure)' if missing else ''
            if cand:
                if len(cand[0]) > k:
                    pooled.setdefault((sc, k), ([], []))[1].append(((cand[0][k][0] - c) / c, cand[0][k][1] - L))
                    dc, dl = rel(cand[0][k][0], c), abs(cand[0][k][1] - L)
                    inside = dc <= fc and dl <= fl
                    line += f'        | {dc:7.2%}  {dl:7.3f}   {"yes" if inside else "NO "}       {"yes" if dc <= tol else "NO"}'
                    cand_ok.append((k, inside, dc <= tol))
                else:
                    line += '        | no such failure'
            print(line)
# Pooled over the packings, per failure: the perturbed runs' and the candidate's deviations from
# their packing's reference (relative in c, absolute in L/H): RMS and mean. A candidate is read as
# within the noise floor at failure k when its RMS deviation is at most the perturbed runs' RMS
# and its mean shift at most twice the perturbed runs' standard error (RMS / sqrt(n)).
print('== pooled over the packings (deviation from the packing\'s reference: c relative, L/H absolute)')
print('   scene  k | perturbed: n  RMS dc/c  mean dc/c  RMS dL/H | candidate: n  RMS dc/c  mean dc/c  RMS dL/H  mean dL/H | within the floor')
for sc, k in sorted(pooled, key=lambda x: (scenes.index(x[0]), x[1])):
    P, C = pooled[(sc, k)]
    pc, pl = [x[0] for x in P], [x[1] for x in P]
    line = f'   {sc:5s}  {k + 1} | {len(P):11d}  {rms(pc):8.2%}  {mean(pc):+9.2%}  {rms(pl):8.3f}'
    if has_cand and C:
        cc, cl = [x[0] for x in C], [x[1] for x in C]
        ok = (rms(cc) <= rms(pc) and abs(mean(cc)) <= 2 * rms(pc) / math.sqrt(len(cc))
              and rms(cl) <= rms(pl) and abs(mean(cl)) <= 2 * rms(pl) / math.sqrt(len(cl)))
        line += f' | {len(C):11d}  {rms(cc):8.2%}  {mean(cc):+9.2%}  {rms(cl):8.3f}  {mean(cl):+9.3f} | {"yes" if ok else "NO"}'
    print(line)
first = [s for s in floor_ok if s[0] == 0]
print(f'== the perturbed runs stay within the 1 % bracket tolerance of the reference: {sum(s[1] for s in floor_ok)} of {len(floor_ok)} failures '
      f'({sum(s[1] for s in first)} of {len(first)} first failures)')
if has_cand:
    cfirst = [s for s in cand_ok if s[0] == 0]
    print(f'== the candidate lies within the noise floor: {sum(s[1] for s in cand_ok)} of {len(cand_ok)} failures it has '
          f'({sum(s[1] for s in cfirst)} of {len(cfirst)} first); within 1 % of the reference: {sum(s[2] for s in cand_ok)} of {len(cand_ok)} '
          f'({sum(s[2] for s in cfirst)} of {len(cfirst)} first)')
EOF
