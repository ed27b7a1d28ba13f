# twbgen developer entry points. Every target works on a fresh clone: the
# virtual environment is created (or reused) and the package installed first.
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
STAMP   = $(VENV)/.installed
# Hash seed fixed so that SymPy's term ordering (and so the printed kernels)
# does not depend on the process.
export PYTHONHASHSEED = 0
export NUMBA_CACHE_DIR ?= $(CURDIR)/.venv/numba-cache

.PHONY: venv regenerate check-generated test validate bench demo clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip setuptools
	$(PY) -m pip install -q -e ".[regen,test,plot]"
	touch $(STAMP)

regenerate: $(STAMP)
	$(PY) -m derive --update

check-generated: $(STAMP)
	$(PY) -m derive --check

test: $(STAMP)
	$(PY) -m derive --check
	$(PY) -m pytest -q

validate: $(STAMP)
	$(PY) -m pytest -q -m slow

bench: $(STAMP)
	PYTHONPATH=$(CURDIR) $(PY) bench/run.py
	PYTHONPATH=$(CURDIR) $(PY) bench/sweep.py
	PYTHONPATH=$(CURDIR) $(PY) bench/runtime.py
	PYTHONPATH=$(CURDIR) $(PY) bench/instructions.py
	PYTHONPATH=$(CURDIR) $(PY) bench/continuation.py
	PYTHONPATH=$(CURDIR) $(PY) bench/integrator.py
	PYTHONPATH=$(CURDIR) $(PY) bench/sections.py
	PYTHONPATH=$(CURDIR) $(PY) bench/sensitivity.py
	PYTHONPATH=$(CURDIR) $(PY) bench/aero_exact.py

demo: $(STAMP)
	mkdir -p out
	$(VENV)/bin/twbgen flutter table_4_3_cas_m75 --vary speed --range 20 150 --points 53 --plot out/flutter_vg.png
	@echo "wrote out/flutter_vg.png"

clean:
	rm -rf $(VENV) out .pytest_cache
