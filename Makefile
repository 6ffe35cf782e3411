# `make demo` and `make test` each set up .venv from nothing with the system python3.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: demo test lint venv clean xvfb

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.installed

venv: $(VENV)/.installed

# The viewer tests need Xvfb and xdotool; install them where apt can, otherwise say how
# to get them (those tests are then skipped with that reason).
xvfb:
	@if ! command -v Xvfb >/dev/null 2>&1 || ! command -v xdotool >/dev/null 2>&1; then \
	  if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	    (apt-get update -qq && apt-get install -y -qq xvfb xdotool >/dev/null) \
	      || echo "note: could not install xvfb/xdotool; viewer tests will be skipped"; \
	  else \
	    echo "note: Xvfb or xdotool missing (Debian/Ubuntu: sudo apt-get install xvfb xdotool); viewer tests will be skipped"; \
	  fi; \
	fi

demo: $(VENV)/.installed
	$(BIN)/hitogata demo --out demo_out

# the tests run on every core (pytest-xdist), a test module's tests on one worker
test: $(VENV)/.installed-test xvfb
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q -n auto --dist loadscope

lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf $(VENV) demo_out
