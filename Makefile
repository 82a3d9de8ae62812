# The two commands of the README: `make reproduce` (the main job) and `make test`.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export HF_HUB_OFFLINE ?= 1
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: help venv test test-fast reproduce reproduce-quick ablations ablations-ours faults benchmark lint clean

help:
	@echo "make test       - run the test suite (creates .venv on first use)"
	@echo "make reproduce  - the main job: data, pre-training, training (5 seeds), Tables II/III -> results/REPORT.md"
	@echo "make reproduce-quick - the same on small schedules, one seed (a first look, ~4 min)"
	@echo "make ablations  - Table IV, the paper's ablations (after make reproduce)"
	@echo "make ablations-ours - what makes Ours+ work: demonstration counts, rate, normalisation (after make reproduce)"
	@echo "make faults     - the fault matrix: FT faults, latency, a rigid tool (after make reproduce, ~5 min)"
	@echo "make benchmark  - physics speed figures"
	@echo "make lint       - ruff"

$(STAMP): pyproject.toml
	@set -e; if [ ! -x $(PY) ]; then \
	  PYBIN=$$(scripts/find_python.sh); echo "creating $(VENV) with $$PYBIN"; \
	  $$PYBIN -m venv $(VENV); fi
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test]"
	@touch $(STAMP)

venv: $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

reproduce: $(STAMP)
	scripts/reproduce.sh

reproduce-quick: $(STAMP)
	QUICK=1 scripts/reproduce.sh

ablations: $(STAMP)
	SET=table4 scripts/ablations.sh

ablations-ours: $(STAMP)
	SET=ours scripts/ablations.sh

faults: $(STAMP)
	scripts/faults.sh

benchmark: $(STAMP)
	$(PY) benchmarks/env_speed.py
	$(PY) benchmarks/policy_latency.py

lint: $(STAMP)
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(VENV) outputs data .pytest_cache
