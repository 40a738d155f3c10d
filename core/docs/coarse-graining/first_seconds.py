"""The reference figures of a landing's first 3 s (core/docs/coarse-graining.md): per
run and detector, the first-impact normal restitution e and horizontal speed kept,
the hops and the highest point above the start; per comparison, the largest |ΔZ|
(tethered minus untethered Z displacement, either detector) and the peak connection
force; mean ± sd over the seeds found (1 to 20).

Usage: python3 first_seconds.py ROOT [T] [--values FILE], where ROOT holds the shard
folders oc{N}-seed{K}/ of `tetherdem paper` (their oc{N}.csv and events.csv; a shard
stopped after T s is enough) and T is the window (s, default 3; 20 for whole runs).
Prints one Markdown row per comparison found (1, 2 and 3), then JSON. With --values, also
writes every figure as a CSV row (comparison, seed, run, detector, figure, value; run
and detector empty for the pair's figures): the calibration test
(tests/tests/calibration.rs) checks the calibrated preset against such a file."""
import csv, json, sys, statistics, os
args = sys.argv[1:]
values_path = None
if '--values' in args:
    i = args.index('--values')
    values_path = args[i + 1]
    del args[i:i + 2]
root = args[0]
T = float(args[1]) if len(args) > 1 else 3.0
def rows(oc, seed):
    d = f"{root}/oc{oc}-seed{seed}"
    p = f"{d}/oc{oc}.csv"
    if not os.path.exists(p):
        return None, None
    r = [{k: float(v) for k, v in x.items()} for x in csv.DictReader(open(p))]
    r = [x for x in r if x['t_s'] <= T + 1e-9]
    ev = list(csv.DictReader(open(f"{d}/events.csv"))) if os.path.exists(f"{d}/events.csv") else []
    return r, ev
def det_figs(r, ev, k):
    d = 'ab'[k]
    bed = [e for e in ev if e['event'] == 'bed' and e['detector'] == d and float(e['t_start_s']) <= T]
    first = bed[0] if bed and bed[0]['t_end_s'] else None
    y0 = r[0][f'{d}_y_m']
    return {
        'e': float(first['restitution']) if first else float('nan'),
        'kept': float(first['speed_kept']) if first else float('nan'),
        'hops': max(0, len(bed) - 1),
        'top_mm': 1000 * max(x[f'{d}_y_m'] - y0 for x in r),
    }
out = {}
for cid, (u, t) in {1: (1, 2), 2: (3, 4), 3: (5, 6)}.items():
    per_seed = []
    for seed in range(1, 21):
        ru, eu = rows(u, seed)
        rt, et = rows(t, seed)
        if not ru or not rt or ru[-1]['t_s'] < T - 0.06 or rt[-1]['t_s'] < T - 0.06:
            continue
        n = min(len(ru), len(rt))
        dz = max(abs((rt[i][f'{d}_z_m'] - rt[0][f'{d}_z_m']) - (ru[i][f'{d}_z_m'] - ru[0][f'{d}_z_m'])) for i in range(n) for d in 'ab') * 1000
        peak = max(x['peak_force_n'] for x in rt[:n])
        dets = [det_figs(ru, eu, k) for k in (0, 1)] + [det_figs(rt, et, k) for k in (0, 1)]
        per_seed.append({'seed': seed, 'max_dz_mm': dz, 'peak_n': peak, 'dets': dets})
    out[cid] = per_seed
def ms(v):
    v = [x for x in v if x == x]
    if not v: return '–'
    if len(v) == 1: return f"{v[0]:.3g}"
    return f"{statistics.mean(v):.3g} ± {statistics.stdev(v):.2g}"
for cid, ps in out.items():
    if not ps: continue
    seeds = [p['seed'] for p in ps]
    allv = lambda key: [d[key] for p in ps for d in p['dets']]
    print(f"| {cid} | {len(ps)} ({', '.join(map(str, seeds))}) | {ms(allv('e'))} | {ms(allv('kept'))} | {ms(allv('hops'))} | {ms(allv('top_mm'))} | {ms([p['max_dz_mm'] for p in ps])} | {ms([p['peak_n'] for p in ps])} |")
print(json.dumps(out))
if values_path:
    with open(values_path, 'w') as f:
        f.write(f"# first_seconds.py {os.path.basename(root.rstrip('/'))} {T:g}: the figures of the first {T:g} s\n")
        f.write("comparison,seed,run,detector,figure,value\n")
        runs = {1: ('OC1', 'OC2'), 2: ('OC3', 'OC4'), 3: ('OC5', 'OC6')}
        for cid, ps in out.items():
            for p in ps:
                for j, d in enumerate(p['dets']):
                    for key in ('e', 'kept', 'hops', 'top_mm'):
                        f.write(f"{cid},{p['seed']},{runs[cid][j // 2]},{'ab'[j % 2]},{key},{d[key]!r}\n")
                for key in ('max_dz_mm', 'peak_n'):
                    f.write(f"{cid},{p['seed']},,,{key},{p[key]!r}\n")
