"""What the LAMMPS scripts of core/bench share: the opening of a granular input."""


def preamble(data):
    """SI units, spheres, a fixed box, granular pairs needing ghost velocities, and
    the atoms of the data file `data`."""
    return f"""
units si
atom_style sphere
boundary f f f
newton off
comm_modify vel yes
read_data {data}
"""
