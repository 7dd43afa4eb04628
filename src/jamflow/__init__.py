"""jamflow: shear jamming and rigidity of 2D frictional disk packings.

The packages follow the pipeline, and their imports point one way (``tests/test_layers.py``),
lowest first:

- :mod:`jamflow.params`, :mod:`jamflow.relaxers` -- the parameter sets (Table I) and the
  relaxers of a quasi-static step, which every stage reads;
- :mod:`jamflow.io` -- frames and where they live: the contact network, its force balance,
  run files, LAMMPS dumps, ingest;
- :mod:`jamflow.analysis` -- the analysis of each frame, and of a run file's frames into the
  per-frame table;
- :mod:`jamflow.simulate` -- one LAMMPS run: plan, start, frames, finish;
- :mod:`jamflow.campaign` -- the fan-out of a config into runs and analyses, what it costs,
  and the aggregation of the tables;
- :mod:`jamflow.figures` -- the SI figures and the per-run diagnostics;
- :mod:`jamflow.commands` and :mod:`jamflow.cli` -- the ``jamflow`` command line.
"""

__version__ = "0.1.0"
