"""A frame's contacts across the sheared y boundary lag the dump's box by one step of tilt."""

from pathlib import Path

import numpy as np
import pytest

from jamflow.io.dumps import DumpBlock, build_frame
from jamflow.io.network import Box

ATOMS = ["id", "type", "radius", "x", "y", "ix", "iy"]
CONTACTS = ["id1", "id2", "fnx", "fny", "ftx", "fty", "dx", "dy"]


def _blocks(lag: float):
    # a 10 x 10 box tilted by xy = 1: disk 1 near the bottom, disk 2 near the top, touching
    # through the y boundary; LAMMPS's dx = x_1 - x_2 of the image, computed lag before the
    # box's last tilt step (the forces precede fix deform's box change in a step)
    L, xy = 10.0, 1.0
    box = Box(L, L, xy)
    atoms = np.array([[1, 1, 0.5, 5.0, 0.2, 0, 0], [2, 1, 0.5, 4.2, 9.4, 0, 0]], float)
    # image of 2 below the box: (4.2 - xy, 9.4 - L); branch 1 -> image: (-1.8, -0.8)
    dx, dy = 5.0 - (4.2 - xy + lag), 0.2 - (9.4 - L)
    contacts = np.array([[1, 2, 0.0, 0.0, 0.0, 0.0, dx, dy]], float)
    a = DumpBlock(Path("atoms"), 7, box, (0.0, 0.0), ATOMS, atoms)
    c = DumpBlock(Path("contacts"), 7, box, (0.0, 0.0), CONTACTS, contacts)
    return a, c


def test_contact_across_y_may_lag_one_tilt_step():
    step = 1e-3  # strain per MD step: the tilt moves by step * Ly = 0.01 in a step
    atoms, contacts = _blocks(lag=0.01)
    fr = build_frame(atoms, contacts, 0, 0.0, strain_per_step=step)
    assert fr.arrays["shift"].tolist() == [[0, -1]]
    assert fr.meta["branch_residual"] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="does not match the atom positions"):
        build_frame(atoms, contacts, 0, 0.0)  # beyond 0.01 r_min without the lag allowed
    # a mismatch beyond one tilt step is still an error
    atoms, contacts = _blocks(lag=0.03)
    with pytest.raises(ValueError, match="off by 0.02"):
        build_frame(atoms, contacts, 0, 0.0, strain_per_step=step)
