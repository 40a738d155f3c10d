"""The candidates' table of core/docs/surrogate.md: each candidate's first-3-s figures
(first_seconds.py) against the full bed's reference windows, and its cost in CPU
seconds per simulated second, from the shards run.sh wrote.

Usage: python3 report.py [OUT] [T]
  OUT  the folder run.sh wrote (default out/surrogate): OUT/<candidate>/ocN-seedK/ and
       OUT/<candidate>/ocN-seedK.time (user s, system s, wall s, peak KB per sitting)
  T    the window (s, default 3)
Prints the Markdown tables and writes OUT/figures.json. Needs only the standard
library."""
import json, os, statistics, subprocess, sys

out = sys.argv[1] if len(sys.argv) > 1 else 'out/surrogate'
T = float(sys.argv[2]) if len(sys.argv) > 2 else 3.0
HERE = os.path.dirname(os.path.abspath(__file__))
FIRST = os.path.join(HERE, '..', 'coarse-graining', 'first_seconds.py')

# The full bed's reference over the first 3 s (core/docs/coarse-graining.md, and
# comparison 2 from this report's runs): mean and sd over beds (and detectors).
REFERENCE = {
    1: {'e': (0.18, 0.07), 'kept': (0.74, 0.05), 'hops': (11.3, 3.3), 'top_mm': (36.7, 7.5),
        'max_dz_mm': (22.2, 11), 'peak_n': (1.62, 0.30)},
    3: {'e': (0.10, 0.14), 'kept': (0.63, 0.18), 'hops': (8.3, 9.0), 'top_mm': (9.7, 19),
        'max_dz_mm': (19.0, 6.6), 'peak_n': (1.45, 0.76)},
}
FIGURES = ['e', 'kept', 'hops', 'top_mm', 'max_dz_mm', 'peak_n']
LABELS = {'e': 'first-impact e', 'kept': 'speed kept', 'hops': 'hops', 'top_mm': 'highest point (mm)',
          'max_dz_mm': 'max |ΔZ| (mm)', 'peak_n': 'peak force (N)'}
CANDIDATES = [
    ('full', 'the full bed (reference)'),
    ('d10', 'bed 0.1 m deep'),
    ('d10-soft10', 'bed 0.1 m deep, grains 10× softer'),
    ('zone30', 'active zone 0.3 m'),
    ('zone25', 'active zone 0.25 m'),
    ('zone20', 'active zone 0.2 m'),
    ('zone15', 'active zone 0.15 m'),
    ('zone30-dt32', 'active zone 0.3 m, step 0.32 of Rayleigh'),
    ('zone30-soft3', 'active zone 0.3 m, grains 3× softer'),
    ('zone30-soft5', 'active zone 0.3 m, grains 5× softer, step 0.3 ms'),
    ('zone20-a1', 'active zone 0.2 m, frozen grains wake above 1 m/s²'),
    ('zone15-a1', 'active zone 0.15 m, frozen grains wake above 1 m/s²'),
]


def window(mean, sd):
    half = max(sd, 0.25 * abs(mean))
    return mean - half, mean + half


def figures(cand):
    """Per comparison: figure -> list of values (per bed and detector, or per bed)."""
    root = os.path.join(out, cand)
    if not os.path.isdir(root):
        return {}
    text = subprocess.run([sys.executable, FIRST, root, str(T)], capture_output=True,
                          text=True, check=True).stdout
    data = json.loads(text.strip().split('\n')[-1])
    res = {}
    for cid, per_seed in data.items():
        if not per_seed:
            continue
        f = {k: [d[k] for p in per_seed for d in p['dets']] for k in ('e', 'kept', 'hops', 'top_mm')}
        f['max_dz_mm'] = [p['max_dz_mm'] for p in per_seed]
        f['peak_n'] = [p['peak_n'] for p in per_seed]
        f['beds'] = [p['seed'] for p in per_seed]
        res[int(cid)] = f
    return res


def cost(cand):
    """(CPU s per simulated s, peak MB, shards) over the candidate's shards that did
    not prepare their bed (loading it from the cache is counted)."""
    root = os.path.join(out, cand)
    cpu, sim, peak, n = 0.0, 0.0, 0.0, 0
    for name in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        if not name.endswith('.time'):
            continue
        man = os.path.join(root, name[:-5], 'manifest.json')
        if not os.path.exists(man):
            continue
        m = json.load(open(man))
        lines = [l.split() for l in open(os.path.join(root, name)) if l[:1].isdigit()]
        if not lines or m.get('status') != 'done':
            continue
        # A shard that prepared its bed spent that time too: left out of the cost.
        log = os.path.join(root, name[:-5] + '.log')
        if os.path.exists(log) and 'bed seed' in open(log, errors='replace').read():
            continue
        cpu += sum(float(l[0]) + float(l[1]) for l in lines)
        sim += m['time_s']
        peak = max(peak, max(float(l[3]) for l in lines) / 1024)
        n += 1
    return (cpu / sim if sim else None), peak, n


def ms(v, prec=2):
    v = [x for x in v if x == x]
    if not v:
        return '–'
    if len(v) == 1:
        return f'{v[0]:.{prec}g}'
    return f'{statistics.mean(v):.{prec}g} ± {statistics.stdev(v):.{prec}g}'


# Seed 1 of the full bed is the full-scale study's (core/docs/full-scale): linked in as
# shards OUT/full/ocN-seed1/ (its time series and events) for first_seconds.py.
for oc in range(1, 7):
    d = os.path.join(out, 'full', f'oc{oc}-seed1')
    src = os.path.join(HERE, '..', 'full-scale')
    if not os.path.exists(os.path.join(d, f'oc{oc}.csv')) and os.path.exists(os.path.join(src, f'oc{oc}.csv')):
        os.makedirs(d, exist_ok=True)
        os.symlink(os.path.abspath(os.path.join(src, f'oc{oc}.csv')), os.path.join(d, f'oc{oc}.csv'))
        os.symlink(os.path.abspath(os.path.join(src, f'oc{oc}_events.csv')), os.path.join(d, 'events.csv'))
all_figs = {c: figures(c) for c, _ in CANDIDATES}
# The full bed's per-detector first-impact e of comparison 1 on seeds 2 and 3
# (core/docs/coarse-graining.md; their shards are not kept), for the plot.
if 1 in all_figs.get('full', {}):
    all_figs['full'][1]['e'] += [0.18, 0.08, 0.14, 0.21, 0.20, 0.25, 0.01, 0.23]
# Comparison 2's reference: the full bed's own runs (seed 1 from the full-scale study,
# seeds 2 and 3 from run.sh full).
if 2 not in REFERENCE:
    f2 = all_figs.get('full', {}).get(2)
    if f2 and len(f2['beds']) >= 2:
        REFERENCE[2] = {k: (statistics.mean([x for x in f2[k] if x == x]),
                            statistics.stdev([x for x in f2[k] if x == x])) for k in FIGURES}
full_cost = cost('full')[0]
summary = {}
for cid in (1, 2, 3):
    if cid not in REFERENCE:
        continue
    ref = REFERENCE[cid]
    print(f'\n### Comparison {cid}, first {T:g} s\n')
    print('| candidate | beds | ' + ' | '.join(LABELS[k] for k in FIGURES) + ' | in window | CPU s per simulated s | cost ratio |')
    print('|---|---|' + '---|' * len(FIGURES) + '---|---|---|')
    print('| full bed, window | 3 | ' + ' | '.join(f'{window(*ref[k])[0]:.3g} – {window(*ref[k])[1]:.3g}' for k in FIGURES) + ' | | | |')
    for cand, label in CANDIDATES:
        f = all_figs[cand].get(cid)
        if not f:
            continue
        ok = []
        cells = []
        for k in FIGURES:
            v = [x for x in f[k] if x == x]
            m = statistics.mean(v) if v else float('nan')
            lo, hi = window(*ref[k])
            inside = lo <= m <= hi
            ok.append(inside)
            cells.append(f'{ms(f[k])}' + ('' if inside else ' ✗'))
        c, peak, n = cost(cand)
        ratio = f'{full_cost / c:.1f}×' if c and full_cost and cand != 'full' else ''
        summary.setdefault(cand, {})[cid] = {'beds': f['beds'], 'in_window': sum(ok), 'figures': {k: f[k] for k in FIGURES}}
        print(f"| {label} | {len(f['beds'])} | " + ' | '.join(cells) + f' | {sum(ok)}/{len(ok)} | {c:.1f} | {ratio} |' if c else
              f"| {label} | {len(f['beds'])} | " + ' | '.join(cells) + f' | {sum(ok)}/{len(ok)} | – | |')
print('\n### Cost\n')
print('| candidate | shards | CPU s per simulated s | against the full bed | peak memory (MB) |')
print('|---|---|---|---|---|')
for cand, label in CANDIDATES:
    c, peak, n = cost(cand)
    if c:
        summary.setdefault(cand, {})['cost'] = {'cpu_s_per_s': c, 'peak_mb': peak, 'shards': n}
        print(f'| {label} | {n} | {c:.1f} | {full_cost / c:.1f}× cheaper | {peak:.0f} |' if full_cost and cand != 'full'
              else f'| {label} | {n} | {c:.1f} | | {peak:.0f} |')
json.dump({'reference': {str(k): v for k, v in REFERENCE.items()}, 'candidates': summary},
          open(os.path.join(out, 'figures.json'), 'w'), indent=1)


# ---- plots (hand-written SVG) ----
def svg_axes(svg, x0, y0, w, h, xr, yr, xlabel, ylabel, title, xticks, yticks):
    svg.append(f'<text x="{x0 + w / 2}" y="{y0 - 10}" text-anchor="middle" font-size="13">{title}</text>')
    svg.append(f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="black"/>')
    X = lambda v: x0 + w * (v - xr[0]) / (xr[1] - xr[0])
    Y = lambda v: y0 + h * (yr[1] - v) / (yr[1] - yr[0])
    for t in xticks:
        svg.append(f'<line x1="{X(t)}" x2="{X(t)}" y1="{y0 + h}" y2="{y0 + h + 4}" stroke="black"/>')
        svg.append(f'<text x="{X(t)}" y="{y0 + h + 16}" text-anchor="middle">{t:g}</text>')
    for t in yticks:
        svg.append(f'<line x1="{x0}" x2="{x0 + w}" y1="{Y(t)}" y2="{Y(t)}" stroke="#e4e4e4"/>')
        svg.append(f'<text x="{x0 - 5}" y="{Y(t) + 4}" text-anchor="end">{t:g}</text>')
    svg.append(f'<text x="{x0 + w / 2}" y="{y0 + h + 34}" text-anchor="middle">{xlabel}</text>')
    svg.append(f'<text x="{x0 - 42}" y="{y0 + h / 2}" text-anchor="middle" transform="rotate(-90 {x0 - 42} {y0 + h / 2})">{ylabel}</text>')
    return X, Y


def restitution_plot(path, cands):
    """First-impact e of every detector, the full bed against each candidate, per comparison."""
    rows = [(c, l) for c, l in CANDIDATES if c in cands and all_figs.get(c)]
    W, H = 820, 110 + 34 * len(rows)
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           '<rect width="100%" height="100%" fill="white"/>']
    x0, y0, w, h = 340, 40, 440, 34 * len(rows)
    X, _ = svg_axes(svg, x0, y0, w, h, (-0.3, 0.8), (0, 1), 'first-impact normal restitution e (dimensionless)', '',
                    'First-impact e of every detector (3 s shards; comparison 1 ●, 2 ■, 3 ▲)',
                    [-0.2, 0, 0.2, 0.4, 0.6, 0.8], [])
    ref = REFERENCE[1]['e']
    lo, hi = window(*ref)
    svg.append(f'<rect x="{X(lo)}" y="{y0}" width="{X(hi) - X(lo)}" height="{h}" fill="#2a7" fill-opacity="0.12"/>')
    svg.append(f'<text x="{X(hi) + 3}" y="{y0 + h + 48}" fill="#2a7">comparison 1 window</text>')
    colour = {1: '#c33', 2: '#36c', 3: '#e90'}
    for i, (c, label) in enumerate(rows):
        y = y0 + 34 * i + 17
        svg.append(f'<text x="{x0 - 8}" y="{y + 4}" text-anchor="end">{label}</text>')
        for cid, f in sorted(all_figs[c].items()):
            for j, e in enumerate(f['e']):
                if e != e:
                    continue
                yy = y - 8 + 16 * (j % 12) / 12 + 2 * (cid - 2)
                cx = X(max(-0.3, min(0.8, e)))
                if cid == 1:
                    svg.append(f'<circle cx="{cx:.1f}" cy="{yy:.1f}" r="3" fill="{colour[cid]}" fill-opacity="0.75"/>')
                elif cid == 2:
                    svg.append(f'<rect x="{cx - 3:.1f}" y="{yy - 3:.1f}" width="6" height="6" fill="{colour[cid]}" fill-opacity="0.75"/>')
                else:
                    svg.append(f'<path d="M{cx:.1f},{yy - 3.5:.1f} l3.5,6.5 h-7 z" fill="{colour[cid]}" fill-opacity="0.75"/>')
    svg.append('</svg>')
    open(path, 'w').write('\n'.join(svg))


def travel_plot(path, cand, label, seeds, duration=20.0):
    """The untethered detector a's X travel against time: the full bed (seed 1, the
    full-scale study) and the candidate's beds, one panel per comparison."""
    import csv as _csv
    W, H = 960, 360
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           '<rect width="100%" height="100%" fill="white"/>']
    full_dir = os.path.join(HERE, '..', 'full-scale')
    for k, (oc, vx) in enumerate(((1, 300), (3, 200), (5, 100))):
        x0, y0, w, h = 70 + k * 300, 50, 240, 240
        X, Y = svg_axes(svg, x0, y0, w, h, (0, duration), (-0.2, 1.8), 'time (s)', 'X travel of detector a (m)',
                        f'OC {oc} (Vx {vx} mm/s, untethered)', [0, 5, 10, 15, 20], [0, 0.5, 1.0, 1.5])
        def line(p, colour, width, dash=''):
            r = list(_csv.DictReader(open(p)))
            x_0 = float(r[0]['a_x_m'])
            pts = ' '.join(f"{X(float(x['t_s'])):.1f},{Y(float(x['a_x_m']) - x_0):.1f}" for x in r if float(x['t_s']) <= duration)
            svg.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="{width}" {dash}/>')
        for s in seeds:
            p = os.path.join(out, cand, f'oc{oc}-seed{s}', f'oc{oc}.csv')
            if os.path.exists(p):
                line(p, '#36c', 1.2, 'stroke-opacity="0.8"')
        p = os.path.join(full_dir, f'oc{oc}.csv')
        if os.path.exists(p):
            line(p, 'black', 2.0)
    svg.append(f'<text x="70" y="{H - 12}">black: the full bed (seed 1, core/docs/full-scale); blue: {label}, one line per bed</text>')
    svg.append('</svg>')
    open(path, 'w').write('\n'.join(svg))


plots = os.environ.get('PLOTS')
if plots:
    restitution_plot(os.path.join(plots, 'first_impact_e.svg'), [c for c, _ in CANDIDATES])
    travel = os.environ.get('TRAVEL')  # candidate whose 20 s runs are in OUT/20s/<TRAVEL>
    if travel:
        travel_plot(os.path.join(plots, 'x_travel.svg'), os.path.join('20s', travel), 'the surrogate' if travel == 'surrogate' else travel, [1, 2, 3])
