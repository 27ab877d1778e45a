# Two commands do all the set-up on a machine that has only python3:
#   make reproduce   venv + install + whole verification suite + figures into report/
#   make test        venv + install + pytest
#   make notebooks   the derivation notebooks executed, with outputs, into report/notebooks/
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: reproduce reproduce-full test notebooks bench lint clean readme-figures

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/avalanches reproduce --report report

# the same with the full studies (verification/studies/scale.py): the whole type map, the long
# opening-angle domains, every trigger of the secondary-avalanche statistics (about an hour)
reproduce-full: $(STAMP)
	AVALANCHES_FULL=1 $(BIN)/avalanches reproduce --report report

test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(BIN)/python -m pytest -q -n auto --dist worksteal

# every notebooks/*.py (jupytext) run by nbclient in a kernel of .venv/bin/python, written
# atomically as report/notebooks/<name>.ipynb; a cell may run NOTEBOOK_TIMEOUT seconds
NOTEBOOK_TIMEOUT ?= 600
notebooks: $(STAMP)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(BIN)/python notebooks/render.py \
	   --out report/notebooks --timeout $(NOTEBOOK_TIMEOUT)

bench: $(STAMP)
	$(BIN)/python -m pytest -q tests --benchmark-enable --benchmark-only

# the figures the README shows, copied from the last `make reproduce`
readme-figures:
	mkdir -p docs
	cp report/figures/fig2-stability-diagram.png report/figures/fig3-avalanche-A.png \
	   report/figures/fig4-avalanche-B.png report/figures/hstop-vs-experiment.png docs/

lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) report .pytest_cache .benchmarks
