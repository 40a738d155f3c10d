"""Reference throughput: the same settled bed stepped by LAMMPS (GRANULAR package), serial.

Usage: bash core/bench/lammps.sh core/bench/lammps_bench.py BED.csv SIDE STEPS [GRAVITY] [DT]
BED.csv is a tetherdem bed (x,y,z,radius,... in metres; the first four columns are
read); the box is x,z in [0,SIDE], floor y=0, y up. The contact law is the model's
Hertz-Mindlin for these grains (G = 1e7 Pa, nu = 0.3, e = 0.8, mu = 1.5); LAMMPS's
rolling model (spring-dashpot-slider, mu_r = 0.1) differs from tetherdem's
constant torque, at a small difference in cost.
Prints one line: natoms=N steps=S cpu_s=T particle_steps_per_cpu_s=R
"""
import os, sys, tempfile, time

from lammps import lammps
from lammps_common import preamble

bed, side, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
g = float(sys.argv[4]) if len(sys.argv) > 4 else 9.81
dt = float(sys.argv[5]) if len(sys.argv) > 5 else 5e-5

rows = [r.split(',')[:4] for r in open(bed).read().split('\n')[1:] if r.strip()]
E, e, nu, mu, mur = 2.6e7, 0.8, 0.3, 1.5, 0.1   # G = 1e7 Pa
xt = (2 * (1 - nu) / (2 - nu)) ** 0.5            # tangential damping matching Hertz-Mindlin (no slip)
model = f"hertz/material {E} {e} {nu} tangential mindlin NULL {xt} {mu} damping coeff_restitution"

with tempfile.TemporaryDirectory() as tmp:
    data = os.path.join(tmp, 'bed.data')
    with open(data, 'w') as f:
        f.write(f"bed\n\n{len(rows)} atoms\n1 atom types\n\n0 {side} xlo xhi\n-0.01 1.0 ylo yhi\n0 {side} zlo zhi\n\nAtoms # sphere\n\n")
        for i, (x, y, z, r) in enumerate(rows, 1):
            f.write(f"{i} 1 {2*float(r)} 2790 {x} {y} {z}\n")
    script = preamble(data) + f"""
pair_style granular
pair_coeff * * {model} rolling sds 1e3 0.0 {mur}
fix wx all wall/gran granular {model} xplane 0.0 {side}
fix wz all wall/gran granular {model} zplane 0.0 {side}
fix wy all wall/gran granular {model} yplane 0.0 NULL
fix integ all nve/sphere
fix grav all gravity {g} vector 0 -1 0
neighbor 0.002 bin
neigh_modify delay 0 every 1 check yes
timestep {dt}
thermo 0
"""
    lmp = lammps(cmdargs=['-log', 'none', '-screen', 'none'])
    lmp.commands_string(script)
    t = time.process_time()
    lmp.command(f"run {steps}")
    cpu = time.process_time() - t
    n = lmp.get_natoms()
    print(f"natoms={n} steps={steps} cpu_s={cpu:.3f} particle_steps_per_cpu_s={n*steps/cpu:.4g}")
