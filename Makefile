# Two commands do everything: `make demo` and `make test` (each sets up .venv first).
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install -q -e ".[dev,peers]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/tamp demo
	mkdir -p out
	$(BIN)/tamp plan --domain home --scene 1 --goal "switch off the light" \
		--json out/demo.json --html out/demo.html

test: $(STAMP)
	$(BIN)/pytest -q

test-fast: $(STAMP)
	$(BIN)/pytest -q -m "not slow"

clean:
	rm -rf $(VENV) build *.egg-info
