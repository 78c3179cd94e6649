# Every target creates .venv on a fresh machine with Python 3.11 and installs what it needs.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: reproduce test validate benchmarks clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/workbench reproduce hoosier_lc0

test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not heavy"

validate: $(STAMP)
	$(BIN)/python -m pytest -q -m heavy

benchmarks: $(STAMP)
	for f in benchmarks/*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) reports/hoosier_lc0 .pytest_cache
