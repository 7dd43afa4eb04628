# jamflow: the two commands a newcomer needs are `make campaign` and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
CORES ?= 2

.PHONY: setup campaign test docs docs-figures docs-tables clean

# Create the virtual environment and install jamflow with LAMMPS, Snakemake and the test tools.
$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	$(PY) -c "from jamflow.simulate.plugin import main; main()"
	touch $@

setup: $(VENV)/.installed

# Set up, then run the default campaign of config.yaml end to end.
campaign: setup
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/snakemake --cores $(CORES)

# The test suite and the linter.
test: setup
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/ruff check src tests benchmarks docs/conf.py docs/_ext
	PATH="$(abspath $(VENV))/bin:$$PATH" $(PY) -m pytest -q -n $(CORES) --dist loadfile

# The documentation site (Sphinx + MyST) into docs/_build/html; any warning is an error. It runs
# the tutorials' code cells (MyST-NB), and reads the built pages back for broken internal links
# and images and for tutorials that show no output or figure (docs/_ext/jamflow_docs.py).
docs: setup
	$(VENV)/bin/sphinx-build -W --keep-going -q -b html docs docs/_build/html

# Redraw every committed figure folder (docs/*/redraw.yaml) from its committed per-frame table.
docs-figures: setup
	$(VENV)/bin/jamflow figures redraw $(dir $(wildcard docs/*/redraw.yaml))

# After `make campaign`: store its per-frame table as docs/figures/frames.csv.gz, redraw the
# folder's figures from it, and copy the two drawn from run files (Fig. 1b, the packing).
docs-tables: setup
	$(VENV)/bin/jamflow figures redraw docs/figures --from results/aggregate/frames.csv
	cp results/figures/fig1b.png results/figures/packing.png docs/figures/

clean:
	rm -rf results logs .snakemake
