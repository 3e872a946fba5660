# The two commands of the README. Everything else is plumbing for them.
#   make run   — install missing packages, build Release, render the built-in Cornell box
#   make test  — install missing packages, build, run the whole CTest suite
BUILD ?= build
JOBS ?= $(shell nproc)
SPP ?= 64

.PHONY: run test build deps bench study study-samplers study-lights clean format

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	@mkdir -p out
	@$(BUILD)/strata render cornell-box --integrator mis --spp $(SPP) -o out/cornell-box.exr -o out/cornell-box.png

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	@$(BUILD)/bench/strata_bench

study: build
	@mkdir -p out/study && $(BUILD)/bench/strata_study out/study | tee out/study/study.md

study-samplers: build
	@mkdir -p out/samplers && $(BUILD)/bench/strata_study_samplers out/samplers | tee out/samplers/samplers.md
	@/usr/bin/python3 scripts/plot-samplers.py out/samplers/samplers.csv docs/images/samplers-convergence.png

study-lights: build
	@mkdir -p out/lights && $(BUILD)/bench/strata_study_lights out/lights | tee out/lights/lights.md
	@/usr/bin/python3 scripts/plot-lights.py out/lights/veach.csv docs/images/veach-plates-selectors.png

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	@rm -rf $(BUILD) out
