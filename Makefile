# flightsim: set-up, demo, tests and benchmark. Every target creates .venv in the repo when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out
# make bench BENCH_ARGS=--update-readme (or --check, --runs 5, ...)
BENCH_ARGS ?=

.PHONY: demo test lint bench figures measurements clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/flightsim run scenarios/climb.yaml --output-dir $(OUT)
	@echo "Log and figure are in $(OUT)/ (open $(OUT)/climb.mcap in Foxglove)."

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python -m flightsim_cli.benchmark --markdown $(BENCH_ARGS)

# The README's figures of one scenario flown by the three models (compare exits 1: the models differ).
figures: $(STAMP)
	for model in jsbsim point-mass paper; do \
	  $(BIN)/flightsim run scenarios/jsbsim-climb.yaml --model $$model -o $(OUT)/$$model --no-plot -q || exit 1; \
	done
	mkdir -p docs/figures
	for model in paper point-mass; do \
	  $(BIN)/flightsim compare $(OUT)/$$model/jsbsim-climb.mcap $(OUT)/jsbsim/jsbsim-climb.mcap \
	    --plot $(OUT)/$$model-vs-jsbsim.png > /dev/null; test $$? -eq 1 || exit 1; \
	  cp $(OUT)/$$model-vs-jsbsim.png docs/figures/; \
	done

# The READMEs' measured figures, one line each ("LABEL: VALUE"; the READMEs cite the labels; about half a minute).
measurements: $(STAMP)
	$(BIN)/python -m flightsim_cli.validation.measurements

clean:
	rm -rf $(OUT) .pytest_cache .ruff_cache
