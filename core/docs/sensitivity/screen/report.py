"""The sensitivity screen's tables, CSV and tornado charts (core/docs/sensitivity.md)
from the sweeps that run.sh writes, against the study over five beds at 5 s.

Usage: python3 report.py [OUT] [DOCS]
  OUT   the folder run.sh wrote (default out/sensitivity): OUT/NAME/points/p0/
  DOCS  where to write screen.csv, screen.md, tornado_c{1,2,3}.svg and a copy of
        each input's comparison.json (default core/docs/sensitivity/screen)
The baseline is the surrogate study over beds 1-5 (core/docs/over-beds/comparison.json):
its metrics at 5 s and its first impacts. Needs only the standard library."""
import csv, json, os, statistics, sys

out = sys.argv[1] if len(sys.argv) > 1 else 'out/sensitivity'
docs = sys.argv[2] if len(sys.argv) > 2 else 'core/docs/sensitivity/screen'
BASE = 'core/docs/over-beds/comparison.json'
END_S = 5.0
# The beds of every input's point (run.sh's --seeds 3).
SEEDS = [1, 2, 3]

# (name as run.sh names it, what it changes from the study's value, a short label)
INPUTS = [
    ('tether-draped-lowest', 'tether at the lowest points, 0.1 m slack, draped (equators, taut)', 'draped tether, lowest points'),
    ('tangential-one-minus-nu', 'G* with (1 − ν): tangential stiffness ×2.43 ((2 − ν))', 'G* with (1 − ν): St × 2.43'),
    ('start-gap-20mm', 'start gap 20 mm (5 mm)', 'start gap 20 mm (5)'),
    ('tether-lowest', 'tether at the lowest points, taut (equators)', 'taut tether, lowest points'),
    ('packing-loose', "one drop spot per grain, bulk packing 0.58 (four, 0.60)", 'packing 0.58 (0.60)'),
    ('modulus-model', "grains' E ×3, the model's 26 MPa (8.67 MPa)", "grains' E × 3, the model's"),
    ('start-gap-2mm', 'start gap 2 mm (5 mm)', 'start gap 2 mm (5)'),
    ('tether-diameter-8mm', 'tether diameter 8 mm (4 mm)', 'tether diameter 8 mm (4)'),
    ('start-rear-0.5m', 'start 0.5 m from the rear wall (0.3 m)', 'start 0.5 m from rear wall (0.3)'),
    ('detector-friction-half', 'grain–detector μs 0.6 (1.2)', 'grain–detector μs 0.6 (1.2)'),
    ('detector-rolling-half', 'grain–detector μr 0.125 (0.25)', 'grain–detector μr 0.125 (0.25)'),
    ('restitution-0.5', 'grain–grain and grain–detector e 0.5 (0.8)', 'restitution 0.5 (0.8)'),
    ('modulus-ten', "grains' E ×10, 86.7 MPa (8.67 MPa)", "grains' E × 10"),
    ('surface-rough-10mm', 'sinusoidal surface roughness 10 mm (flat)', 'surface roughness 10 mm (0)'),
]
# (key, label, unit, colour): the comparison's figures, then the first impact's.
FIGURES = [
    ('dx', 'max |ΔX|', 'mm', '#1f77b4'),
    ('dy', 'max |ΔY|', 'mm', '#ff7f0e'),
    ('dz', 'max |ΔZ|', 'mm', '#2ca02c'),
    ('force', 'peak connection force', 'N', '#d62728'),
    ('final_dx_a', 'final ΔX of a', '%', '#9467bd'),
    ('e', 'first-impact e', '', '#8c564b'),
    ('kept', 'first-impact speed kept', '', '#e377c2'),
]


def mean_sd(v):
    v = [x for x in v if x is not None]
    if not v:
        return None, None
    return statistics.mean(v), (statistics.stdev(v) if len(v) > 1 else 0.0)


def impacts(doc, ocs, what, seeds=None):
    """Each detector's first impact figure `what` over the runs of conditions `ocs`
    (on beds `seeds`, or all)."""
    return [d[what] for r in doc['runs'] if r['oc'] in ocs and r['status'] == 'done'
            and (seeds is None or r['seed'] in seeds)
            for d in r['detectors'] if d.get(what) is not None]


def figures(comp, doc, seeds=None):
    """{key: (mean, sd)} of one comparison `comp` of study `doc` (its first impacts
    on beds `seeds` only, when given)."""
    g = lambda k, sub=None: (comp[k][sub] if sub else comp[k])
    s = lambda k, sub=None: (comp[k + '_sd'][sub] if sub else comp[k + '_sd'])
    f = {
        'dx': (g('max_dev_mm', 'x'), s('max_dev_mm', 'x')),
        'dy': (g('max_dev_mm', 'y'), s('max_dev_mm', 'y')),
        'dz': (g('max_dev_mm', 'z'), s('max_dev_mm', 'z')),
        'force': (g('peak_connection_force_n'), s('peak_connection_force_n')),
        'final_dx_a': (g('final_dx_pct', 'a'), s('final_dx_pct', 'a')),
    }
    ocs = comp['ocs']
    f['e'] = mean_sd(impacts(doc, ocs, 'first_restitution', seeds))
    f['kept'] = mean_sd(impacts(doc, ocs, 'first_speed_kept', seeds))
    return f


def baseline(seeds):
    """The study over five beds at END_S: {comparison: {key: (mean, sd)}}. The first
    impacts are each run's own, so their mean is taken on the point's beds `seeds`
    (the same beds, paired) and their spread over all five."""
    doc = json.load(open(BASE))
    at = next(e for e in doc['end_times'] if abs(e['end_s'] - END_S) < 1e-9)
    ocs = {c['id']: c['ocs'] for c in doc['comparisons']}
    res = {}
    for c in at['comparisons']:
        c = dict(c, ocs=ocs[c['id']])
        f = figures(c, doc)
        paired = figures(c, doc, seeds)
        for k in ('e', 'kept'):
            f[k] = (paired[k][0], f[k][1])
        res[c['id']] = f
    return res, doc['seeds']


def main():
    base, base_seeds = baseline(SEEDS)
    rows, done, cost = [], [], []
    os.makedirs(docs, exist_ok=True)
    # The costs already reported, for inputs whose runs are no longer in OUT.
    committed_cost = []
    if os.path.exists(os.path.join(docs, 'cost.csv')):
        committed_cost = list(csv.DictReader(open(os.path.join(docs, 'cost.csv'))))
    for name, what, short in INPUTS:
        p = os.path.join(out, name, 'points', 'p0', 'comparison.json')
        runs = os.path.join(out, name, 'points', 'p0', 'runs')
        if not os.path.exists(p):
            # An input screened earlier (on another machine): its committed copy.
            p = os.path.join(docs, f'{name}.json')
            runs = None
            if not os.path.exists(p):
                continue
        doc = json.load(open(p))
        if abs(doc['duration_s'] - END_S) > 1e-9 or doc['seed_list'] != SEEDS:
            sys.exit(f'{p}: a {doc["duration_s"]} s study on beds {doc["seed_list"]}, not {END_S} s on {SEEDS}')
        missing = [f"OC {r['oc']} seed {r['seed']}" for r in doc['runs'] if r['status'] != 'done']
        if missing or doc.get('not_compared'):
            print(f'{name}: not finished ({", ".join(missing) or doc["not_compared"]}); left out')
            continue
        done.append((name, what, short))
        if runs is None:
            cost += [dict(input=name, run=r['run'], wall_s=float(r['wall_s']))
                     for r in committed_cost if r['input'] == name]
        else:
            for r in sorted(os.listdir(runs)):
                m = json.load(open(os.path.join(runs, r, 'manifest.json')))
                cost.append(dict(input=name, run=r, wall_s=round(m.get('wall_s', 0.0), 1)))
            with open(os.path.join(docs, f'{name}.json'), 'w') as f:
                json.dump(doc, f, indent=1)
        for c in doc['comparisons']:
            fp = figures(c, doc)
            for key, label, unit, _ in FIGURES:
                bm, bs = base[c['id']][key]
                pm, ps = fp[key]
                change = pm - bm
                z = change / bs if bs else None
                rows.append(dict(input=name, comparison=c['id'], figure=key, unit=unit,
                                 baseline_mean=bm, baseline_sd=bs, point_mean=pm, point_sd=ps,
                                 change=change, change_in_sd=z,
                                 beyond_spread=z is not None and abs(z) > 1.0))
    with open(os.path.join(docs, 'screen.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ['input'])
        w.writeheader()
        for r in rows:
            w.writerow(r)
    with open(os.path.join(docs, 'cost.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=['input', 'run', 'wall_s'])
        w.writeheader()
        for r in cost:
            w.writerow(r)
    write_markdown(rows, done, base_seeds, cost)
    for c in (1, 2, 3):
        tornado(os.path.join(docs, f'tornado_c{c}.svg'), c, [r for r in rows if r['comparison'] == c], done)


def fmt(x, unit):
    if x is None:
        return '–'
    p = 2 if unit in ('', 'N') else 1
    return f'{x:.{p}f}'


def write_markdown(rows, done, base_seeds, cost):
    what = {n: w for n, w, _ in done}
    lines = [f'Baseline: the surrogate over beds 1–{base_seeds} at {END_S:g} s (its first impacts: '
             'the mean on beds 1–3, the same beds as the inputs\', and the sd over all five); each input '
             'over beds 1–3. A cell: the change of the figure\'s mean over beds, and in brackets that '
             'change in units of the baseline\'s spread over beds (sd); **bold** where it is beyond '
             'the spread (more than 1 sd).', '']
    for c in (1, 2, 3):
        lines += [f'**Comparison {c}**', '',
                  '| input | ' + ' | '.join(md(f'{l} ({u})' if u else l) for _, l, u, _ in FIGURES) + ' |',
                  '|---|' + '---|' * len(FIGURES)]
        base_cells = []
        for key, _, unit, _ in FIGURES:
            r = next((r for r in rows if r['comparison'] == c and r['figure'] == key), None)
            base_cells.append('–' if r is None else f"{fmt(r['baseline_mean'], unit)} ± {fmt(r['baseline_sd'], unit)}")
        lines.append('| baseline (mean ± sd) | ' + ' | '.join(base_cells) + ' |')
        for name, _, _ in done:
            cells = []
            for key, _, unit, _ in FIGURES:
                r = next(r for r in rows if r['input'] == name and r['comparison'] == c and r['figure'] == key)
                z = '–' if r['change_in_sd'] is None else f"{r['change_in_sd']:+.1f}"
                cell = f"{'+' if r['change'] >= 0 else ''}{fmt(r['change'], unit)} ({z})"
                cells.append(f'**{cell}**' if r['beyond_spread'] else cell)
            lines.append(f'| {what[name]} | ' + ' | '.join(cells) + ' |')
        lines.append('')
    # Which inputs move which figures beyond the spread, over the three comparisons.
    lines += ['**Beyond the spread over beds** (comparisons where the change exceeds 1 sd):', '',
              '| input | ' + ' | '.join(md(l) for _, l, _, _ in FIGURES) + ' | in all |',
              '|---|' + '---|' * (len(FIGURES) + 1)]
    for name, _, _ in done:
        cells, total = [], 0
        for key, _, _, _ in FIGURES:
            hit = [str(r['comparison']) for r in rows
                   if r['input'] == name and r['figure'] == key and r['beyond_spread']]
            total += len(hit)
            cells.append(', '.join(hit) if hit else '–')
        lines.append(f'| {what[name]} | ' + ' | '.join(cells) + f' | {total} of {3 * len(FIGURES)} |')
    lines.append('')
    total = sum(r['wall_s'] for r in cost)
    per = ', '.join(f"{n}: {sum(r['wall_s'] for r in cost if r['input'] == n) / 60:.0f}" for n, _, _ in done)
    lines += [f'**Cost:** {len(cost)} runs, {total / 3600:.2f} CPU-hours (each run\'s wall time on a core of '
              f'its own, two at a time; cost.csv), in CPU-minutes per input: {per}.', '']
    with open(os.path.join(docs, 'screen.md'), 'w') as f:
        f.write('\n'.join(lines))
    print('\n'.join(lines))
    # The same tables in the report, between its markers.
    page = os.path.join(os.path.dirname(docs.rstrip('/')), '..', 'sensitivity.md')
    if os.path.exists(page):
        text = open(page).read()
        a, b = '<!-- screen -->', '<!-- /screen -->'
        if a in text and b in text:
            pre, rest = text.split(a, 1)
            post = rest.split(b, 1)[1]
            open(page, 'w').write(pre + a + '\n' + '\n'.join(lines) + b + post)


def tornado(path, c, rows, done):
    """Horizontal bars: for each input (largest effect on top) one bar per figure, its
    change in units of the baseline's spread over beds; bars beyond the axis (±ZCAP)
    end in an arrow with their value."""
    ZCAP = 8.0
    effect = lambda name: max((abs(r['change_in_sd'] or 0) for r in rows if r['input'] == name), default=0)
    order = sorted(done, key=lambda d: -effect(d[0]))
    W, left, right, top = 900, 250, 50, 50
    bar, gap = 7, 14
    band = bar * len(FIGURES) + gap
    n = max(1, len(order))
    H = top + band * n + 70
    zmax = min(ZCAP, float(int(max([abs(r['change_in_sd'] or 0) for r in rows] + [2.0])) + 1))
    x = lambda z: left + (z + zmax) / (2 * zmax) * (W - left - right)
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{W / 2}" y="20" text-anchor="middle" font-size="14">Comparison {c}: change of each figure in units of its spread over beds (surrogate, 5 s)</text>']
    s.append(f'<rect x="{x(-1)}" y="{top}" width="{x(1) - x(-1)}" height="{band * n}" fill="#eeeeee"/>')
    for k in range(-int(zmax), int(zmax) + 1, 1 if zmax <= 6 else 2):
        s.append(f'<line x1="{x(k)}" y1="{top}" x2="{x(k)}" y2="{top + band * n}" stroke="#cccccc" stroke-width="{1.5 if k == 0 else 0.5}"/>')
        s.append(f'<text x="{x(k)}" y="{top + band * n + 15}" text-anchor="middle">{"0" if k == 0 else f"{k:+d}"}</text>')
    s.append(f'<text x="{x(0)}" y="{top + band * n + 32}" text-anchor="middle">change of the mean over beds / sd over beds (grey: within ±1 sd)</text>')
    for i, (name, _, short) in enumerate(order):
        y0 = top + i * band + gap / 2
        s.append(f'<text x="{left - 8}" y="{y0 + bar * len(FIGURES) / 2 + 4}" text-anchor="end">{esc(short)}</text>')
        for j, (key, _, _, colour) in enumerate(FIGURES):
            r = next(r for r in rows if r['input'] == name and r['figure'] == key)
            z0 = r['change_in_sd'] or 0.0
            z = max(-zmax, min(zmax, z0))
            a, b = sorted((x(0), x(z)))
            yb = y0 + j * bar
            s.append(f'<rect x="{a:.1f}" y="{yb:.1f}" width="{max(b - a, 0.5):.1f}" height="{bar - 1}" fill="{colour}"/>')
            if abs(z0) > zmax:
                tip = x(z) + (6 if z > 0 else -6)
                s.append(f'<path d="M{x(z):.1f},{yb - 1:.1f} L{tip:.1f},{yb + (bar - 1) / 2:.1f} L{x(z):.1f},{yb + bar:.1f} Z" fill="{colour}"/>')
                s.append(f'<text x="{tip + (3 if z > 0 else -3):.1f}" y="{yb + bar - 1:.1f}" font-size="9" text-anchor="{"start" if z > 0 else "end"}">{z0:+.1f}</text>')
    ly, lx = H - 18, 20
    for key, label, unit, colour in FIGURES:
        s.append(f'<rect x="{lx}" y="{ly - 9}" width="10" height="10" fill="{colour}"/>')
        s.append(f'<text x="{lx + 14}" y="{ly}">{esc(label)}</text>')
        lx += 14 + 7 * len(label) + 18
    s.append('</svg>')
    with open(path, 'w') as f:
        f.write('\n'.join(s))


def md(t):
    """`t` for a Markdown table cell (its pipes escaped)."""
    return t.replace('|', '\\|')


def esc(t):
    return t.replace('&', '&amp;').replace('<', '&lt;').replace('>', '&gt;')


main()
