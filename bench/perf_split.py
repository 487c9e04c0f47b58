# Where a `demla cliff` run's CPU time goes, from perf samples with call graphs:
#   perf record --call-graph dwarf -F 99 -o perf.data -- build/release/compare/demla cliff SCENE --out DIR ...
#   perf script -i perf.data -F comm,ip,sym --no-inline > perf.txt
#   python3 bench/perf_split.py perf.txt
# Splits the samples by phase (the first of PHASES found in the stack: the preparation's stages, a
# weathering trial, a follow to rest, ...) and by component (the innermost frame that names
# one: the contact force pass, the integration passes, neighbour rebuilds, guards, monitors,
# HDF5 output, state copies, ...); gnuplot's samples (the figures) apart. Shares of CPU
# samples: on a shared machine the proportions hold, the seconds do not.
import sys, collections
def samples(path):
    comm, stack = None, []
    for line in open(path):
        if not line.strip():
            if comm is not None: yield comm, stack
            comm, stack = None, []
            continue
        if not line.startswith('\t') and not line.startswith(' '):
            comm = line.split()[0]; stack = []
        else:
            parts = line.strip().split(None, 1)
            stack.append(parts[1] if len(parts) > 1 else '')
    if comm is not None: yield comm, stack
PHASES = [  # (name, substring): the first whose substring is in some frame of the stack
    ('preparation (stages)', 'run_stages'),
    ('preparation (make_state)', 'make_state'),
    ('weathering: trials', 'weathering_trial'),
    ('weathering: follow to rest', 'follow_to_rest'),
    ('weathering: onset/rest read-outs and events', 'weather_successive'),
    ('limit analysis', 'demla::la::'),
]
COMPONENTS = [  # innermost first match
    ('contact force pass', 'contact_forces<'),
    ('integration: kick-drift', 'kick_drift<'),
    ('integration: finish (walls, gravity, damping, kick)', 'finish_block<'),
    ('neighbour rebuilds', 'rebuild_neighbours'),
    ('wall read-out/servos', 'wall_readout'),
    ('guards (check_guards)', 'check_guards'),
    ('monitors (compute_monitors/energies)', 'compute_monitors'),
    ('monitors (compute_monitors/energies)', 'compute_energies'),
    ('kinetic-energy stop', 'kinetic_energy_J'),
    ('output: HDF5 run files', 'H5'),
    ('output: HDF5 run files', 'RunOutput'),
    ('state copies (State operator=)', 'State::State'),
    ('state copies (State operator=)', 'operator='),
    ('erosion (remove_particles)', 'remove_particles'),
]
ph = collections.Counter(); co = collections.Counter(); both = collections.Counter(); total = 0
for comm, st in samples(sys.argv[1]):
    total += 1
    if comm != 'demla':
        p = 'figures (gnuplot processes)'; c = 'gnuplot'
    else:
        p = 'other (start-up, record, figures data, JSON)'
        for name, key in PHASES:
            if any(key in f for f in st): p = name; break
        c = 'other'
        for f in st:
            hit = None
            for name, key in COMPONENTS:
                if key in f: hit = name; break
            if hit: c = hit; break
    ph[p] += 1; co[c] += 1; both[(p, c)] += 1
print(f'{total} samples')
print('\n# by phase')
for k, v in ph.most_common(): print(f'{100*v/total:6.1f} %  {k}')
print('\n# by component')
for k, v in co.most_common(): print(f'{100*v/total:6.1f} %  {k}')
print('\n# phase x component (>= 0.3 %)')
for (p, c), v in both.most_common():
    if 100*v/total >= 0.3: print(f'{100*v/total:6.1f} %  {p:45s} {c}')
