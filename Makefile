# Two commands do all the set-up on a machine that has only python3:
#   make reproduce   venv + install + whole verification suite + figures into report/
#   make test        venv + install + pytest
#   make notebooks   the derivation notebooks executed, with outputs, into report/notebooks/
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: reproduce test notebooks bench lint clean readme-figures

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# pip byte-compiles what it installs one file after another (~30 s of a ~50 s install);
# --no-compile and compileall on every core instead (21 s + 24 s on two cores, measured),
# beside it the A-h kernels compiled into numba's cache once (~18 s on one core), which
# every test worker and run then loads instead of compiling it itself
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --no-compile --upgrade pip
	$(BIN)/python -m pip install --quiet --no-compile -e ".[test]"
	$(BIN)/python -m compileall -q -j 0 $(VENV)/lib > /dev/null & \
	  $(BIN)/python -c "from numerics.avalanche.simulator import warm_up; warm_up()"; \
	  wait
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/avalanches verify --report report
	$(BIN)/avalanches figures --report report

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
	   report/figures/fig4-avalanche-B.png docs/

lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) report .pytest_cache .benchmarks
