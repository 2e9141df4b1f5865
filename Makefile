# Two commands for a new user on a fresh machine:
#   make demo   create .venv, install, evaluate the shipped agents against the baselines, write a figure
#   make test   create .venv, install, run the test suite
#   (make test-fast: the same without the slow training, optimizer and sweep tests)
VENV ?= .venv
PY := $(VENV)/bin/python
EXTRAS ?= train,plots,dev,optimal,ray

.PHONY: install demo test test-fast bench figures

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# CPU build of torch first (a bare "torch" requirement would pull a multi-GB CUDA build)
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e ".[$(EXTRAS)]"
	touch $@

install: $(VENV)/.installed

demo: install
	$(VENV)/bin/libration demo --out results

test: install
	$(PY) -m pytest

# development loop: everything but the training, optimizer and sweep tests (CI runs `make test`)
test-fast: install
	$(PY) -m pytest -m "not slow"

bench: install
	$(PY) scripts/benchmark.py

figures: install
	$(PY) scripts/reproduce_figures.py --out docs/figures
