# enginelab — set-up, demo, tests and benchmarks. Needs only Python >= 3.11 with pip and venv.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench clean

# (Re)install only when the project's requirements change.
$(STAMP): pyproject.toml constraints.txt
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e ".[test]"
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/enginelab drive --out demo-output --overwrite

# pytest exits 5 when it collects no tests: a suite that runs nothing is a failure here. The test
# files run in parallel, one process per core, each file's tests in one process (their shared,
# compiled runs made once).
test: $(STAMP)
	@$(BIN)/python -m pytest -n auto --dist loadfile; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "pytest collected no tests: failing"; exit 1; fi; exit $$rc

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e ".[test,bench]"
	$(BIN)/python benchmarks/run.py --write BENCHMARKS.md

clean:
	rm -rf $(VENV) demo-output out .pytest_cache .hypothesis .jax_cache .jax_cache-units
