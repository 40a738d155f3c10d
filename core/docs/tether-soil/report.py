"""The tables and plots of core/docs/tether-soil.md from the studies that run.sh
writes (one `tetherdem paper` study per preset and tether geometry).

Usage: python3 report.py OUT [DOCS]
  OUT   the folder run.sh wrote (default out/tether-soil): OUT/<preset>/<geometry>/
  DOCS  where to copy each study's comparison.md and comparison.json, the full bed's
        time series and the plots (default core/docs/tether-soil)
Prints the Markdown tables. Needs only the standard library."""
import csv, json, os, shutil, statistics, sys

out = sys.argv[1] if len(sys.argv) > 1 else 'out/tether-soil'
docs = sys.argv[2] if len(sys.argv) > 2 else 'core/docs/tether-soil'
GEOMETRIES = [
    ('equator', "the study's: equators, straight"),
    ('lowest', 'lowest points, straight'),
    ('draped-lowest', 'lowest points, 0.1 m slack, draped, moving with the pair'),
    ('draped-lowest-rest', 'lowest points, 0.1 m slack, draped, at rest'),
    ('draped-equator', 'equators, 0.1 m slack, draped'),
]
FULL_SCALE = 'core/docs/full-scale'


def ms(v, prec=1):
    v = [x for x in v if x is not None]
    if not v:
        return '–'
    if len(v) == 1:
        return f'{v[0]:.{prec}f}'
    return f'{statistics.mean(v):.{prec}f} ± {statistics.stdev(v):.{prec}f}'


def rows(path, t_max=None):
    r = [{k: float(x) for k, x in row.items()} for row in csv.DictReader(open(path))]
    return [x for x in r if t_max is None or x['t_s'] <= t_max + 1e-9]


def runs_of(study):
    """Per (oc, seed): the manifest and the rows of every shard of a study."""
    res = {}
    root = os.path.join(study, 'runs')
    for d in sorted(os.listdir(root)):
        m = json.load(open(os.path.join(root, d, 'manifest.json')))
        csvs = [f for f in os.listdir(os.path.join(root, d)) if f.startswith('oc') and f.endswith('.csv')]
        res[(m['oc'], m['seed'])] = (m, rows(os.path.join(root, d, csvs[0])) if csvs else [])
    return res


def comparison_rows(study, comparisons):
    """One Markdown row per comparison of a study, and its figures."""
    c = json.load(open(os.path.join(study, 'comparison.json')))
    runs = runs_of(study)
    out_rows = []
    for cmp in c['comparisons']:
        if cmp['id'] not in comparisons:
            continue
        u, t = cmp['ocs']
        seeds = c['seed_list']
        soil = [runs[(t, s)][0].get('tether_soil') for s in seeds if (t, s) in runs]
        soil = [x for x in soil if x]
        share = [100 * x['contact_share'] for x in soil]
        touch = [x['first_touch_s'] for x in soil]
        f = cmp['findings']
        n = len(f['per_seed'])
        dev = cmp['max_dev_mm_before_wall']
        sd = cmp.get('max_dev_mm_before_wall_sd', {'x': 0, 'y': 0, 'z': 0})
        peak = cmp['peak_connection_force_n_before_wall']
        peak_sd = cmp.get('peak_connection_force_n_before_wall_sd')
        largest = ', '.join(f'{k} {v}' for k, v in f['dominant_axis'].items() if v)
        out_rows.append({
            'cmp': cmp['id'],
            'share': ms(share, 2),
            'touch': ms(touch, 2) if all(x is not None for x in touch) else f"{ms([x for x in touch if x is not None], 2)} ({sum(x is not None for x in touch)} of {len(touch)})",
            'soil_peak': ms([x['peak_force_n'] for x in soil], 2),
            'soil_impulse': ms([x['impulse_n_s'] for x in soil], 3),
            'peak': f'{peak:.2f}' + (f' ± {peak_sd:.2f}' if peak_sd is not None and n > 1 else ''),
            'dev': '/'.join(f'{dev[k]:.0f}' for k in 'xyz') + (' (± ' + '/'.join(f'{sd[k]:.0f}' for k in 'xyz') + ')' if n > 1 else ''),
            'less': f"{f['tethered_travels_less']['a']}/{f['tethered_travels_less']['b']} of {n}",
            'closer': f"{f['tethered_closer_in_z']} of {n}",
            'largest': largest,
            'y_smallest': f"{f['y_smallest']} of {n}",
            'falls': f"{c['peak_force_falls_with_vx']['count']} of {len(c['peak_force_falls_with_vx']['per_seed'])}",
        })
    return out_rows


HEAD = ('| geometry | comparison | tethered run on the soil (% of the run) | first touch (s) '
        '| soil impulse on the tether (N·s) | peak soil force on it (N) | peak connection force (N) '
        '| max ΔX/ΔY/ΔZ (mm) | tethered a/b less forward | closer in Z | largest deviation | Y smallest |\n'
        '|---|---|---|---|---|---|---|---|---|---|---|---|\n')


def preset_table(preset, comparisons):
    text = HEAD
    for g, label in GEOMETRIES:
        study = os.path.join(out, preset, g)
        if not os.path.exists(os.path.join(study, 'comparison.json')):
            continue
        for r in comparison_rows(study, comparisons):
            text += (f"| {label} | {r['cmp']} | {r['share']} | {r['touch']} | {r['soil_impulse']} | {r['soil_peak']} "
                     f"| {r['peak']} | {r['dev']} | {r['less']} | {r['closer']} | {r['largest']} | {r['y_smallest']} |\n")
        dst = os.path.join(docs, preset, g)
        os.makedirs(dst, exist_ok=True)
        for f in ('comparison.md', 'comparison.json'):
            shutil.copy(os.path.join(study, f), dst)
    return text


def svg_plot(path, title, series, y_label, t_max, log=False):
    """A small SVG line plot: `series` is [(label, colour, [(t, y)])]."""
    import math
    W, H, L, R, T, B = 640, 300, 60, 160, 30, 40
    ys = [y for _, _, pts in series for _, y in pts if y is not None and (y > 0 or not log)]
    if not ys:
        return
    lo, hi = (1e-3, 10 ** math.ceil(math.log10(max(ys)))) if log else (0, max(ys) * 1.05)
    def X(t):
        return L + (W - L - R) * t / t_max
    def Y(y):
        if log:
            y = max(y, lo)
            f = (math.log10(y) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
        else:
            f = (y - lo) / (hi - lo)
        return H - B - (H - T - B) * f
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{L}" y="18" font-size="13">{title}</text>',
         f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
         f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>',
         f'<text x="{(L+W-R)/2}" y="{H-8}" text-anchor="middle">t (s)</text>',
         f'<text x="14" y="{(T+H-B)/2}" transform="rotate(-90 14 {(T+H-B)/2})" text-anchor="middle">{y_label}</text>']
    for k in range(int(t_max) + 1):
        s.append(f'<text x="{X(k)}" y="{H-B+15}" text-anchor="middle">{k}</text>')
    ticks = [10 ** e for e in range(round(math.log10(lo)), round(math.log10(hi)) + 1)] if log else [lo + (hi - lo) * i / 4 for i in range(5)]
    for v in ticks:
        s.append(f'<line x1="{L-4}" y1="{Y(v)}" x2="{W-R}" y2="{Y(v)}" stroke="#ddd"/>')
        s.append(f'<text x="{L-6}" y="{Y(v)+4}" text-anchor="end">{v:g}</text>')
    for i, (label, colour, pts) in enumerate(series):
        # On a log axis a zero sits on the floor, so a line never bridges a gap.
        d = ' '.join(f'{X(t):.1f},{Y(y):.1f}' for t, y in pts if y is not None)
        s.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{d}"/>')
        s.append(f'<line x1="{W-R+10}" y1="{T+16*i}" x2="{W-R+30}" y2="{T+16*i}" stroke="{colour}" stroke-width="2"/>')
        s.append(f'<text x="{W-R+34}" y="{T+16*i+4}">{label}</text>')
    s.append('</svg>')
    open(path, 'w').write('\n'.join(s))


COLOURS = {'equator': '#444444', 'lowest': '#1f77b4', 'draped-lowest': '#d62728',
           'draped-lowest-rest': '#9467bd', 'draped-equator': '#2ca02c'}


def full_table():
    """Comparison 1 on the full bed, seed 1, first 3 s; the study's geometry from the
    committed full-scale run."""
    text = ('| geometry | tethered run on the soil (% of steps; of samples) | first touch (s) | most grain–rod contacts '
            '| soil impulse on the tether (N·s) | peak soil force on it (N) | peak connection force (N) '
            '| max ΔX/ΔY/ΔZ (mm) | tethered a/b less forward | closer in Z | largest / smallest deviation |\n'
            '|---|---|---|---|---|---|---|---|---|---|---|\n')
    force, soil = [], []
    for g, label in GEOMETRIES:
        if g == 'equator':
            u, t = rows(f'{FULL_SCALE}/oc1.csv', 3.0), rows(f'{FULL_SCALE}/oc2.csv', 3.0)
        else:
            d = os.path.join(out, 'full', g)
            if not os.path.exists(os.path.join(d, 'oc2.csv')):
                continue
            u, t = rows(os.path.join(d, 'oc1.csv'), 3.0), rows(os.path.join(d, 'oc2.csv'), 3.0)
            dst = os.path.join(docs, 'full', g)
            os.makedirs(dst, exist_ok=True)
            for f in ('oc1.csv', 'oc2.csv', 'oc2_events.csv', 'comparison.md', 'comparison.json'):
                if os.path.exists(os.path.join(d, f)):
                    shutil.copy(os.path.join(d, f), dst)
        n = min(len(u), len(t))
        dev = {}
        for ax in 'xyz':
            dev[ax] = max(abs((t[i][f'{k}_{ax}_m'] - t[0][f'{k}_{ax}_m']) - (u[i][f'{k}_{ax}_m'] - u[0][f'{k}_{ax}_m']))
                          for i in range(n) for k in 'ab') * 1000
        # The study's signed findings at 3 s: forward travel, final Z gap, axes.
        dx = [(t[n - 1][f'{k}_x_m'] - t[0][f'{k}_x_m']) - (u[n - 1][f'{k}_x_m'] - u[0][f'{k}_x_m']) for k in 'ab']
        gap = lambda r, i: abs(r[i]['b_z_m'] - r[i]['a_z_m'])
        closer = gap(t, n - 1) < gap(u, n - 1)
        largest = max('xyz', key=lambda a: dev[a]).upper()
        smallest = min('xyz', key=lambda a: dev[a]).upper()
        share = 100 * sum(r['tether_contacts'] > 0 for r in t) / len(t)
        most = max(r['tether_contacts'] for r in t)
        peak = max(r['peak_force_n'] for r in t)
        mpath = os.path.join(out, 'full', g, 'runs', 'oc2-seed1', 'manifest.json')
        soil_m = json.load(open(mpath)).get('tether_soil') if os.path.exists(mpath) else None
        if soil_m:
            share_cell = f"{100 * soil_m['contact_share']:.1f}; {share:.1f}"
            touch = '–' if soil_m['first_touch_s'] is None else f"{soil_m['first_touch_s']:.2f}"
            imp, sp, most = f"{soil_m['impulse_n_s']:.3f}", f"{soil_m['peak_force_n']:.2f}", soil_m['max_contacts']
        else:
            first = next((r['t_s'] for r in t if r['tether_contacts'] > 0), None)
            share_cell, touch, imp, sp = f'–; {share:.1f}', '–' if first is None else f'{first:.2f}', '–', '–'
        text += (f"| {label} | {share_cell} | {touch} | {most:.0f} | {imp} | {sp} | {peak:.2f} "
                 f"| {dev['x']:.1f}/{dev['y']:.1f}/{dev['z']:.1f} "
                 f"| {'yes' if dx[0] < 0 else 'no'}/{'yes' if dx[1] < 0 else 'no'} ({dx[0]*1000:+.1f}/{dx[1]*1000:+.1f} mm) "
                 f"| {'yes' if closer else 'no'} | {largest} / {smallest} |\n")
        force.append((g, COLOURS[g], [(r['t_s'], r['peak_force_n']) for r in t]))
        if 'soil_tether_force_n' in t[0]:
            soil.append((g, COLOURS[g], [(r['t_s'], r['soil_tether_force_n']) for r in t]))
    os.makedirs(docs, exist_ok=True)
    svg_plot(os.path.join(docs, 'full_connection_force.svg'),
             'Full bed, Vx 300 mm/s, tethered: largest connection force between samples', force, 'force (N)', 3.0, log=True)
    svg_plot(os.path.join(docs, 'full_soil_force.svg'),
             "Full bed, Vx 300 mm/s, tethered: the soil's force on the tether at the samples", soil, 'force (N)', 3.0, log=True)
    return text


if __name__ == '__main__':
    print('## Calibrated preset, comparisons 1–3, 3 beds, 20 s\n')
    print(preset_table('calibrated', [1, 2, 3]))
    print('## Reduced preset, comparison 1, 3 beds, 20 s\n')
    print(preset_table('reduced', [1]))
    print('## Full bed, comparison 1, seed 1, first 3 s\n')
    print(full_table())
