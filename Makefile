# Two commands do all the set-up on a machine that has only python3:
#   make reproduce   venv + install + whole verification suite + figures into report/
#   make test        venv + install + pytest
#   make notebooks   the derivation notebooks executed, with outputs, into report/notebooks/
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: reproduce reproduce-full test notebooks bench lint clean readme-figures docs docs-check

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/avalanches reproduce --report report

# the same with the full studies (verification/studies/scale.py): the whole type map, the long
# opening-angle domains, every trigger of the secondary-avalanche statistics (37 min when
# last timed whole, before the claims against experiments)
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

# the documentation site from the last `make reproduce` (and the notebooks), warnings as errors
docs: $(STAMP) notebooks
	$(BIN)/python -m avalanches.site docs --report report
	$(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html

# the built site opened in headless Chromium (docs/check.py): pages load, images and internal
# links resolve, no console error; screenshots in docs/_build/screenshots. Without a report
# (a fresh clone, CI) the site is built from the stand-in report of tests/data first.
# Chromium is Debian's package: installed here where missing (needs root; says so otherwise).
docs-check: $(STAMP)
	@command -v chromium >/dev/null || { echo "docs-check: installing Debian's chromium"; \
	  if [ "$$(id -u)" = 0 ]; then DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
	  chromium >/dev/null || { apt-get update -q >/dev/null && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium >/dev/null; }; \
	  else echo "docs-check: chromium is missing and installing it needs root"; exit 1; fi; }
	@$(BIN)/python -c "import playwright" 2>/dev/null || $(BIN)/python -m pip install -q playwright
	@if [ ! -f docs/_build/html/index.html ]; then \
	  $(BIN)/python -m avalanches.site docs --report $${REPORT:-tests/data/report-standin} && \
	  $(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html; fi
	$(BIN)/python docs/check.py

# the figures the README shows, copied from the last `make reproduce`
readme-figures:
	mkdir -p docs
	cp report/figures/fig2-stability-diagram.png report/figures/fig3-avalanche-A.png \
	   report/figures/fig4-avalanche-B.png report/figures/hstop-vs-experiment.png docs/

lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) report .pytest_cache .benchmarks
