"""The surrogate with the tether in the soil (core/docs/surrogate.md): comparison 1 with
the tether at the detectors' lowest points, first 3 s, the surrogate's beds against the
full bed's seed 1 (core/docs/tether-soil/full/lowest, from core/docs/tether-soil.md).

Usage: python3 tether_soil.py STUDY, where STUDY is the output of
  tetherdem paper --scale surrogate --oc 1,2 --seeds 3 --duration 3 \
    --set tether.attach_below_equator_deg=90 --out STUDY
Prints a Markdown table. Needs only the standard library."""
import csv, json, os, statistics, sys

study = sys.argv[1]
FULL = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'tether-soil', 'full', 'lowest')
# The full bed's step-level figures of its tethered run (its manifest is not kept):
# core/docs/tether-soil.md, "lowest points, straight".
FULL_STEPS = {'share_steps_pct': 7.4, 'first_touch_s': 0.03, 'impulse_n_s': 0.091, 'soil_peak_n': 6.01}


def rows(p, t_max=3.0):
    r = [{k: float(v) for k, v in x.items()} for x in csv.DictReader(open(p))]
    return [x for x in r if x['t_s'] <= t_max + 1e-9]


def sample_figures(u, t):
    n = min(len(u), len(t))
    dev = {ax: 1000 * max(abs((t[i][f'{k}_{ax}_m'] - t[0][f'{k}_{ax}_m']) - (u[i][f'{k}_{ax}_m'] - u[0][f'{k}_{ax}_m']))
                          for i in range(n) for k in 'ab') for ax in 'xyz'}
    return {
        'share_samples_pct': 100 * sum(r['tether_contacts'] > 0 for r in t) / len(t),
        'connection_peak_n': max(r['peak_force_n'] for r in t),
        'dx_mm': dev['x'], 'dy_mm': dev['y'], 'dz_mm': dev['z'],
    }


full = dict(sample_figures(rows(os.path.join(FULL, 'oc1.csv')), rows(os.path.join(FULL, 'oc2.csv'))), **FULL_STEPS)
beds = []
for seed in range(1, 21):
    d1 = os.path.join(study, 'runs', f'oc1-seed{seed}')
    d2 = os.path.join(study, 'runs', f'oc2-seed{seed}')
    done = lambda d: os.path.exists(os.path.join(d, 'manifest.json')) and \
        json.load(open(os.path.join(d, 'manifest.json'))).get('status') == 'done'
    if not (done(d1) and done(d2)):
        continue
    f = sample_figures(rows(os.path.join(d1, 'oc1.csv')), rows(os.path.join(d2, 'oc2.csv')))
    soil = json.load(open(os.path.join(d2, 'manifest.json'))).get('tether_soil') or {}
    f.update({'share_steps_pct': 100 * soil.get('contact_share', 0.0), 'first_touch_s': soil.get('first_touch_s'),
              'impulse_n_s': soil.get('impulse_n_s'), 'soil_peak_n': soil.get('peak_force_n')})
    beds.append((seed, f))

LABELS = [('share_steps_pct', 'tethered run on the soil (% of steps)'), ('share_samples_pct', '(% of samples)'),
          ('first_touch_s', 'first touch (s)'), ('impulse_n_s', 'soil impulse on the tether (N·s)'),
          ('soil_peak_n', 'peak soil force on it (N)'), ('connection_peak_n', 'peak connection force (N)'),
          ('dx_mm', 'max |ΔX| (mm)'), ('dy_mm', 'max |ΔY| (mm)'), ('dz_mm', 'max |ΔZ| (mm)')]
print(f"| figure | full bed (seed 1) | surrogate (beds {', '.join(str(s) for s, _ in beds)}) | per bed |")
print('|---|---|---|---|')
for k, label in LABELS:
    v = [f[k] for _, f in beds if f.get(k) is not None]
    cell = f'{statistics.mean(v):.3g} ± {statistics.stdev(v):.2g}' if len(v) > 1 else (f'{v[0]:.3g}' if v else '–')
    print(f"| {label} | {full[k]:.3g} | {cell} | {', '.join(f'{x:.3g}' for x in v)} |")
