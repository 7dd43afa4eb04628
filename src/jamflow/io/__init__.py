"""Frames and where they live: a frame's contact network, its force balance, run files, LAMMPS
dumps, ingest and the writer lock.

The lowest stage package: the simulation writes frames through it, the analysis reads them
through it, and it imports no other stage (``tests/test_layers.py``).

- :mod:`~jamflow.io.network`: one frame in memory, the contact network in a sheared periodic
  box (the type every stage passes around);
- :mod:`~jamflow.io.forcebalance`: a frame's force balance, recomputed from its stored
  contacts;
- :mod:`~jamflow.io.runlock`: one writer per run file;
- :mod:`~jamflow.io.runfile`: the per-run HDF5 file;
- :mod:`~jamflow.io.dumps`: LAMMPS text dumps into run-file frames;
- :mod:`~jamflow.io.ingest`: a user's own LAMMPS dumps into a run file.
"""
