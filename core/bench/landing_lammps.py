"""LAMMPS side of the landing cross-check (see landing.sh): the same bed, detectors
and contact law as tetherdem's scenario, stepped by LAMMPS's GRANULAR package.

Usage: lammps.sh landing_lammps.py SCENARIO.toml BED.csv TETHERDEM_DETECTORS.csv OUT.csv [DT] [DURATION]

SCENARIO.toml is tetherdem's scenario (every key used here must be written out);
BED.csv is tetherdem's bed format (x,y,z,radius,vx,vy,vz,wx,wy,wz[,fixed], SI; fixed
grains are frozen); the detectors start where tetherdem's run put them (the first
row of its detectors.csv). OUT.csv gets t_s and the detectors' positions (m) and
velocities (m/s) every step, with tetherdem's column names.

The mapping (tetherdem -> LAMMPS):
- Hertz with damping from e: `hertz/material E e nu ... damping coeff_restitution`.
  LAMMPS forms E* = E/(2(1-nu^2)) and G* = E/(4(2-nu)(1+nu)) from one (E, nu) per
  pair, so a pair of two materials gets the (E', nu') that reproduces tetherdem's
  mixed E* and G*: nu' = (4r-1)/(2r-1) with r = G*/E*, E' = 2(1-nu'^2) E*.
- Mindlin tangential: `tangential mindlin NULL xt mu` gives k_t = 8 G* a; xt =
  sqrt(4 G*/E*) makes the tangential damping sqrt(8 G*)/sqrt(2 E*) times the normal.
- Walls: `fix wall/gran` takes the particle as its own partner (E* = E/(2(1-nu^2))),
  which is tetherdem's `wall_material = "grains"`.
- Rolling friction is off in both. LAMMPS caps friction on the total normal force,
  keeps the damping in a sliding history, and takes the full radii as the spins'
  levers in the contact velocity (its torques take r - delta/2): the scenario must
  say the same ([conventions]).
"""
import csv, math, os, sys, tempfile, tomllib

from lammps import lammps
from lammps_common import preamble


def need(table, key, where):
    if key not in table:
        sys.exit(f"landing_lammps.py: the scenario must set {where}{key}")
    return table[key]


def moduli(m):
    e, nu = m["youngs_modulus_pa"], m["poisson_ratio"]
    return e, nu, e / (2 * (1 + nu))


def pair_model(ma, mb, props):
    """(LAMMPS model string) for materials ma, mb with pair properties props."""
    ea, nua, ga = moduli(ma)
    eb, nub, gb = moduli(mb)
    e_star = 1 / ((1 - nua**2) / ea + (1 - nub**2) / eb)
    g_star = 1 / ((2 - nua) / ga + (2 - nub) / gb)
    r = g_star / e_star
    nu_eq = (4 * r - 1) / (2 * r - 1)
    e_eq = 2 * (1 - nu_eq**2) * e_star
    # Check the round trip: LAMMPS's E* and G* from (E', nu').
    assert abs(e_eq / (2 * (1 - nu_eq**2)) - e_star) < 1e-9 * e_star
    assert abs(e_eq / (4 * (2 - nu_eq) * (1 + nu_eq)) - g_star) < 1e-9 * g_star
    xt = math.sqrt(4 * g_star / e_star)
    if props["rolling_friction"] != 0:
        sys.exit("landing_lammps.py: rolling friction must be 0 (LAMMPS's rolling model differs)")
    return (f"hertz/material {e_eq!r} {props['restitution']!r} {nu_eq!r} "
            f"tangential mindlin NULL {xt!r} {props['friction']!r} damping coeff_restitution")


def main():
    scen_path, bed_path, det_path, out_path = sys.argv[1:5]
    with open(scen_path, "rb") as f:
        s = tomllib.load(f)
    conv = need(s, "conventions", "")
    lammps_conv = {"coulomb_cap": "total", "sliding_history": "spring_and_damping",
                   "contact_velocity_lever": "full_radius", "rolling_model": "own_spin"}
    for key, value in lammps_conv.items():
        if need(conv, key, "conventions.") != value:
            sys.exit(f"landing_lammps.py: the scenario must use LAMMPS's conventions: "
                     f"conventions.{key} = \"{value}\"")
    if need(s["groove"], "wall_material", "groove.") != "grains":
        sys.exit("landing_lammps.py: groove.wall_material must be \"grains\"")
    dt = float(sys.argv[5]) if len(sys.argv) > 5 else need(s["time_step"], "dt_s", "time_step.")
    duration = float(sys.argv[6]) if len(sys.argv) > 6 else need(s, "duration_s", "")
    g = need(s, "gravity_m_s2", "")
    assert g[0] == 0 and g[2] == 0 and g[1] < 0, "gravity along -Y only"
    length, width = s["groove"]["length_x_m"], s["groove"]["width_z_m"]
    gm = need(s["grains"], "material", "grains.")
    d = s["detectors"]
    dm, dr, dmass = d["material"], d["radius_m"], d["mass_kg"]
    inertia = d["inertia_kg_m2"]
    assert all(abs(inertia[i][i] - 0.4 * dmass * dr * dr) < 1e-12 for i in range(3)), \
        "the detectors must be uniform spheres (inertia 2/5 m R^2), as LAMMPS's"
    p = s["pairs"]

    with open(bed_path) as f:
        rows = list(csv.reader(f))[1:]
    grains = [[float(v) for v in r] for r in rows if r]
    with open(det_path) as f:
        det0 = next(csv.DictReader(f))
    dets = [[float(det0[f"{k}_{c}_m"]) for c in "xyz"] + [float(det0[f"{k}_v{c}_m_s"]) for c in "xyz"]
            for k in "ab"]

    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "bed.data")
        n = len(grains)
        with open(data, "w") as f:
            f.write(f"landing\n\n{n + 2} atoms\n2 atom types\n\n0 {length} xlo xhi\n"
                    f"-0.01 2.0 ylo yhi\n0 {width} zlo zhi\n\nAtoms # sphere\n\n")
            for i, r in enumerate(grains, 1):
                f.write(f"{i} 1 {2 * r[3]!r} {gm['density_kg_m3']!r} {r[0]!r} {r[1]!r} {r[2]!r}\n")
            rho_d = dmass / (4 / 3 * math.pi * dr**3)
            for k, dd in enumerate(dets):
                f.write(f"{n + 1 + k} 2 {2 * dr!r} {rho_d!r} {dd[0]!r} {dd[1]!r} {dd[2]!r}\n")
            f.write("\nVelocities\n\n")
            for i, r in enumerate(grains, 1):
                v = r[4:10] if len(r) >= 10 else [0.0] * 6
                f.write(f"{i} " + " ".join(repr(x) for x in v) + "\n")
            for k, dd in enumerate(dets):
                f.write(f"{n + 1 + k} {dd[3]!r} {dd[4]!r} {dd[5]!r} 0 0 0\n")
        fixed = [i for i, r in enumerate(grains, 1) if len(r) > 10 and r[10] != 0]
        gw = pair_model(gm, gm, p["grain_wall"])
        dw = pair_model(dm, gm, p["detector_wall"])
        dump = os.path.join(tmp, "dets.txt")
        script = preamble(data) + f"""
group grains type 1
group dets type 2
pair_style granular
pair_coeff 1 1 {pair_model(gm, gm, p['grain_grain'])}
pair_coeff 1 2 {pair_model(gm, dm, p['grain_detector'])}
pair_coeff 2 2 {pair_model(dm, dm, p['detector_detector'])}
fix gwx grains wall/gran granular {gw} xplane 0.0 {length}
fix gwz grains wall/gran granular {gw} zplane 0.0 {width}
fix gwy grains wall/gran granular {gw} yplane 0.0 NULL
fix dwx dets wall/gran granular {dw} xplane 0.0 {length}
fix dwz dets wall/gran granular {dw} zplane 0.0 {width}
fix dwy dets wall/gran granular {dw} yplane 0.0 NULL
fix integ all nve/sphere
fix grav all gravity {-g[1]!r} vector 0 -1 0
neighbor 0.005 bin
neigh_modify delay 0 every 1 check yes
timestep {dt!r}
thermo 0
dump d dets custom 1 {dump} id x y z vx vy vz
dump_modify d sort id format float %.17g
"""
        if fixed:
            script += "group fixed id " + " ".join(map(str, fixed)) + "\nfix frz fixed freeze\n"
        lmp = lammps(cmdargs=["-log", "none", "-screen", "none"])
        lmp.commands_string(script)
        steps = round(duration / dt)
        lmp.command(f"run {steps}")
        lmp.close()
        out = ["t_s," + ",".join(f"{k}_{c}_m" for k in "ab" for c in "xyz") + "," +
               ",".join(f"{k}_v{c}_m_s" for k in "ab" for c in "xyz")]
        with open(dump) as f:
            lines = f.read().split("\n")
        k = 0
        while k < len(lines):
            if lines[k].startswith("ITEM: TIMESTEP"):
                step = int(lines[k + 1])
                atoms = [lines[k + 9].split(), lines[k + 10].split()]
                pos = [a[1:4] for a in atoms]
                vel = [a[4:7] for a in atoms]
                out.append(",".join([repr(step * dt)] + pos[0] + pos[1] + vel[0] + vel[1]))
                k += 11
            else:
                k += 1
    with open(out_path, "w") as f:
        f.write("\n".join(out) + "\n")
    print(f"LAMMPS: {n} grains ({len(fixed)} fixed), 2 detectors, {steps} steps of {dt:g} s -> {out_path}")


if __name__ == "__main__":
    main()
