# Two entry points (README "Quick start"): `make demo` flies the paper's circle,
# `make test` runs the suite. Both create the local virtualenv first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/cooplift fly mission_configs/paper-circle.yaml --out runs/demo

test: $(STAMP)
	$(BIN)/ruff check gcs sim_bridge tests bench
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/physics.py

clean:
	rm -rf $(VENV) runs .pytest_cache
