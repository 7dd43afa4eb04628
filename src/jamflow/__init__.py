"""jamflow: shear jamming and rigidity of 2D frictional disk packings.

The package is organised one module per topic:

- :mod:`jamflow.rigidity`   -- the (k, l) pebble game, rigid clusters, stressed regions
- :mod:`jamflow.io.network`    -- the contact network of one frame in a sheared periodic box
- :mod:`jamflow.rattlers`   -- recursive rattler removal (SI section III)
- :mod:`jamflow.mobilization` -- mobilized (sliding) contacts (SI section VI)
- :mod:`jamflow.percolation` -- winding-number percolation of rigid clusters (SI section IV)
- :mod:`jamflow.stress`     -- the stress tensor from contacts and velocities
- :mod:`jamflow.analysis`   -- the per-frame analysis that yields one table row per frame
"""

__version__ = "0.1.0"
