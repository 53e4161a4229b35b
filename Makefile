# coop_mapping: the two commands are `make demo` and `make test` (see README.md).
SHELL := /bin/bash
.DEFAULT_GOAL := help
.PHONY: help deps build test bench demo eval eval-worlds lint format clean

help:
	@echo "make demo   - install what is missing, build, run the scenario, write out/demo/"
	@echo "make test   - install what is missing, build, run all gtests and rostests"
	@echo "make bench  - Release build, run benchmarks, write out/bench/bench.json"
	@echo "make eval   - strategy evaluation (out/eval/)"
	@echo "make eval-worlds - scenario + model_eval + coop_sim on every world (out/eval_worlds/)"
	@echo "make lint   - catkin_lint -W1, clang-format --dry-run -Werror, no rostest retry (CI)"
	@echo "make format - clang-format -i over src/ include/ test/ bench/"

deps:
	@bash scripts/install_deps.sh

build: deps
	@bash scripts/build.sh

test: deps
	@bash scripts/run_tests.sh

bench: deps
	@bash scripts/run_bench.sh

demo: deps
	@bash scripts/run_demo.sh

eval: deps
	@bash scripts/run_eval.sh

eval-worlds: deps
	@bash scripts/run_eval_worlds.sh

lint: deps
	@bash scripts/lint.sh

format: deps
	@bash scripts/lint.sh --fix

clean:
	rm -rf build out
