# Every target creates .venv on a fresh machine with Python 3.11 and installs what it needs.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: reproduce test validate benchmarks clean

# SfePy ships only a source distribution: its build dependencies are constrained by
# constraints/build.txt (pip >= 25.3 reads --build-constraint; PIP_CONSTRAINT no longer reaches
# build environments).
$(STAMP): pyproject.toml constraints/build.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade 'pip>=25.3'
	$(BIN)/python -m pip install -q --build-constraint constraints/build.txt -e '.[test]'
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
