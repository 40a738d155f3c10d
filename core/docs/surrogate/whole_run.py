"""The whole-run check of core/docs/surrogate.md: the surrogate's 20 s runs on several
beds against the full bed's 20 s runs (seed 1, core/docs/full-scale), comparisons 1-3.

Per comparison (OC 1/2, 3/4, 5/6):
- the untethered detector a's X travel at 2, 5 and 10 s (pass: the surrogate's mean
  over beds within ± 10 % of the full bed's);
- the walls touched and the time of the first wall contact (pass: the same walls, and
  the mean time within ± 0.5 s);
- max |ΔX|, |ΔY|, |ΔZ| (tethered minus untethered displacement, either detector) and
  the peak connection force, over the run and up to the first wall (pass: the
  surrogate's mean within ± 25 % of the full bed's, or the full bed's value inside the
  surrogate's spread over beds, mean ± 1 sd).

Usage: python3 whole_run.py OUT_CANDIDATE [T]
  OUT_CANDIDATE  shards ocN-seedK/ of `tetherdem paper` (run.sh's OUT/<candidate>)
  T              the run's length (s, default 20); shards shorter than T are left out
Prints Markdown tables. Needs only the standard library."""
import csv, os, statistics, sys

root = sys.argv[1]
T = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
FULL = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'full-scale')


def load(path_csv, path_events):
    r = [{k: float(v) for k, v in x.items()} for x in csv.DictReader(open(path_csv))]
    ev = list(csv.DictReader(open(path_events))) if os.path.exists(path_events) else []
    return r, ev


def shard(oc, seed):
    d = os.path.join(root, f'oc{oc}-seed{seed}')
    p = os.path.join(d, f'oc{oc}.csv')
    if not os.path.exists(p):
        return None
    r, ev = load(p, os.path.join(d, 'events.csv'))
    return (r, ev) if r and r[-1]['t_s'] >= T - 0.06 else None


def full(oc):
    return load(os.path.join(FULL, f'oc{oc}.csv'), os.path.join(FULL, f'oc{oc}_events.csv'))


def at(r, t):
    return min(r, key=lambda x: abs(x['t_s'] - t))


def walls(ev):
    w = [(float(e['t_start_s']), e['wall']) for e in ev if e['event'] == 'wall' and float(e['t_start_s']) <= T]
    return (min(w)[0] if w else None), sorted({x[1] for x in w})


def figures(u, t):
    """The figures of one comparison from its untethered and tethered runs."""
    (ru, eu), (rt, et) = u, t
    f = {}
    for s in (2, 5, 10):
        f[f'a_x_travel_{s}s_m'] = at(ru, s)['a_x_m'] - ru[0]['a_x_m']
    w_u, names_u = walls(eu)
    w_t, names_t = walls(et)
    first = min([w for w in (w_u, w_t) if w is not None], default=None)
    f['first_wall_s'] = first
    f['walls'] = ' '.join(sorted(set(names_u) | set(names_t))) or 'none'
    n = min(len(ru), len(rt))
    for name, end in (('run', T), ('before_wall', first if first is not None else T)):
        idx = [i for i in range(n) if ru[i]['t_s'] <= end + 1e-9]
        for axis in 'xyz':
            f[f'max_d{axis}_mm_{name}'] = 1000 * max(
                abs((rt[i][f'{d}_{axis}_m'] - rt[0][f'{d}_{axis}_m']) - (ru[i][f'{d}_{axis}_m'] - ru[0][f'{d}_{axis}_m']))
                for i in idx for d in 'ab')
        f[f'peak_n_{name}'] = max(rt[i]['peak_force_n'] for i in idx)
    return f


def verdict(key, ref, vals):
    vals = [v for v in vals if v is not None]
    if ref is None or not vals:
        return '–', None
    m = statistics.mean(vals)
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
    if key.startswith('a_x_travel'):
        ok = abs(m - ref) <= 0.10 * abs(ref)
    elif key == 'first_wall_s':
        ok = abs(m - ref) <= 0.5
    else:
        ok = abs(m - ref) <= 0.25 * abs(ref) or (m - sd <= ref <= m + sd)
    return f'{m:.3g} ± {sd:.2g}' if len(vals) > 1 else f'{m:.3g}', ok


KEYS = ['a_x_travel_2s_m', 'a_x_travel_5s_m', 'a_x_travel_10s_m', 'first_wall_s',
        'max_dx_mm_run', 'max_dy_mm_run', 'max_dz_mm_run', 'peak_n_run',
        'max_dx_mm_before_wall', 'max_dy_mm_before_wall', 'max_dz_mm_before_wall', 'peak_n_before_wall']
for cid, (u, t) in {1: (1, 2), 2: (3, 4), 3: (5, 6)}.items():
    ref = figures(full(u), full(t))
    per = []
    for seed in range(1, 21):
        su, st = shard(u, seed), shard(t, seed)
        if su and st:
            per.append((seed, figures(su, st)))
    if not per:
        continue
    print(f'\n### Comparison {cid} (OC {u} and {t}), {T:g} s: the full bed (seed 1) against beds {", ".join(str(s) for s, _ in per)}\n')
    print('| figure | full bed | surrogate (mean ± sd over beds) | per bed | pass |')
    print('|---|---|---|---|---|')
    passed = 0
    for k in KEYS:
        vals = [f[k] for _, f in per]
        cell, ok = verdict(k, ref[k], vals)
        passed += bool(ok)
        r = ref[k]
        each = ', '.join('–' if v is None else f'{v:.3g}' for v in vals)
        print(f"| {k} | {'–' if r is None else f'{r:.3g}'} | {cell} | {each} | {'yes' if ok else ('no' if ok is not None else '–')} |")
    same = all(f['walls'] == ref['walls'] for _, f in per)
    print(f"| walls touched | {ref['walls']} | {'; '.join(f['walls'] for _, f in per)} | | {'yes' if same else 'no'} |")
    print(f'\n{passed + same} of {len(KEYS) + 1} figures pass.')
