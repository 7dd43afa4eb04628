"""Sub-commands of the ``jamflow`` command line (see :mod:`jamflow.cli`)."""
