# The project's commands, in one place. CI runs `make test` (.ci/run).
CARGO ?= cargo
PYTHON ?= python3
SHELL := /bin/bash
# The virtual environment the Python module is installed into (by pip, from pyproject.toml).
VENV ?= .venv
# pip's maturin build uses the workspace's target directory, so the extension reuses what the
# release build before it compiled (in CI: about 1 min instead of 3) instead of building every
# dependency again in a temporary one.
PIP_INSTALL = CARGO_TARGET_DIR=$(CURDIR)/target $(1)/bin/pip install --quiet
# CI builds a clean clone once: the bookkeeping of incremental compilation (on in the release
# profile, for development) only costs time there. Exported, so pip's maturin build matches the
# release build's flags and reuses what it compiled.
ifeq ($(CI),true)
export CARGO_INCREMENTAL := 0
endif

.PHONY: demo test bench bench-report memory-check python-env wheel-test portable-parity tradeoff implicit-matrix contact-cost design-study design-figures paper-figures docs view-check

# Set everything up (optimized build, the Python module in .venv) and run an example
# unfolding: the paper's 3-loop Fig. 6 run, from the CLI and from Python (pictures and the
# interactive view out/resch-3-view.html).
demo:
	$(CARGO) build --release --workspace
	$(PYTHON) -m venv $(VENV)
	$(call PIP_INSTALL,$(VENV)) ".[plot,progress]"
	mkdir -p out
	./target/release/origami-fpm check examples/resch-3-paper.toml
	./target/release/origami-fpm run examples/resch-3-paper.toml --summary out/resch-3-paper.json
	./target/release/origami-fpm pattern resch --loops 3 --svg out/resch-3-pattern.svg
	$(VENV)/bin/python examples/python/unfold.py out

# A fresh virtual environment with the module and its test extras, installed by pip.
python-env:
	rm -rf $(VENV)-test
	$(PYTHON) -m venv $(VENV)-test
	$(call PIP_INSTALL,$(VENV)-test) ".[test]"

# The wheel as users install it: `maturin build --release` (maturin from pip, as pyproject's
# build-system names it), installed with its dependencies into a fresh virtual environment,
# then a smoke script run from outside the source tree: a 1-loop scene for a few steps, its
# sizes and dihedrals, the license metadata. The build reuses the workspace's target directory
# and, when python-env made one, the interpreter path pip's build of it used: pyo3 rebuilds
# itself for another path, so only the wheel is packed again.
WHEEL_PYTHON = $(if $(wildcard $(VENV)-test/bin/python3),$(VENV)-test/bin/python3,$(VENV)-wheel/bin/python3)
wheel-test:
	rm -rf $(VENV)-wheel target/wheel-test
	$(PYTHON) -m venv $(VENV)-wheel
	$(VENV)-wheel/bin/pip install --quiet "$$(sed -n 's/^requires = \["\(maturin[^"]*\)"\]/\1/p' pyproject.toml)"
	CARGO_TARGET_DIR=$(CURDIR)/target $(VENV)-wheel/bin/maturin build --release --quiet \
	  --interpreter $(WHEEL_PYTHON) --out target/wheel-test
	$(VENV)-wheel/bin/pip install --quiet target/wheel-test/origami_fpm-*.whl
	cd target/wheel-test && $(CURDIR)/$(VENV)-wheel/bin/python $(CURDIR)/python/tests/wheel_smoke.py

# The portable kernels (built without runtime CPU dispatch, for the x86-64 baseline) against the
# dispatched ones (AVX2 on a CPU that has it): the same state hashes for a physical-mass run, a
# paper-regime run with contact and a rigid-bar run.
PARITY_RUNS = "examples/resch-3-physical.toml 3 0.01 1" "examples/resch-3-paper.toml 8 3 1" \
  "examples/resch-3-rigid.toml 3 2 1"
portable-parity:
	$(CARGO) build --release --quiet -p origami-fpm-diagnostics --bin state-hash --no-default-features
	cp target/release/state-hash target/release/state-hash-portable
	$(CARGO) build --release --quiet -p origami-fpm-diagnostics --bin state-hash
	@for run in $(PARITY_RUNS); do \
	  a=$$(target/release/state-hash $$run | sed 's/ wall .*//') && \
	  b=$$(target/release/state-hash-portable $$run | sed 's/ wall .*//') || exit 1; \
	  if [ "$$a" != "$$b" ]; then echo "portable-parity: $$run: dispatched $$a, portable $$b"; exit 1; fi; \
	  echo "portable-parity: $$run: $$a"; \
	done

# Every test: first the Debian chromium the Python suite's browser test drives
# (tools/install-chromium.sh installs it when it is missing; an apt failure shows before the long
# Rust suites, not after), then formatting, lints as errors (also of the contact-cost study's
# build with the contact-probe counters), docs as errors, the Rust suites
# (optimized), then, in a fresh virtual environment, the Python type checks (mypy --strict on
# the package; stubtest: the extension's stub against the compiled module) and the Python suite,
# then the wheel test.
test:
	./tools/install-chromium.sh
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --workspace --all-targets -- -D warnings
	$(CARGO) clippy --release -p origami-fpm-diagnostics --features contact-probe --bin contact-cost -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --release --no-deps --workspace
	set -o pipefail; $(CARGO) test --release --workspace 2>&1 | tee .test.log
	$(MAKE) --no-print-directory portable-parity
	$(MAKE) --no-print-directory python-env
	MYPY_CACHE_DIR=$(VENV)-test/.mypy_cache $(VENV)-test/bin/python -m mypy
	MYPY_CACHE_DIR=$(VENV)-test/.mypy_cache $(VENV)-test/bin/python -m mypy.stubtest --mypy-config-file pyproject.toml origami_fpm._core
	set -o pipefail; $(VENV)-test/bin/python -m pytest -q -p no:cacheprovider python/tests 2>&1 | tee -a .test.log
	$(MAKE) --no-print-directory wheel-test
	@awk '/^test result:/ {p += $$4; f += $$6} \
	      /[0-9]+ passed/ && !/^test result:/ {for (i = 1; i < NF; i++) {if ($$(i+1) ~ /^passed/) p += $$i; if ($$(i+1) ~ /^failed/) f += $$i}} \
	      END {printf "tests: %d passed, %d failed\n", p, f}' .test.log
	@rm -f .test.log

# The benchmarks, written to docs/results/benchmarks.md (command, date, commit and machine in
# its first line) by benches/bench.py: every case of the criterion benchmarks (the benches/
# package: criterion is built for it alone, not for the tests; one time step, what MCAP logging
# costs) in a process of its own, 3 rounds, and the 8-loop paper scene run to rest by the CLI
# with contact auto and off, on 1 thread and 2; about 10 min on 2 free cores.
# BASELINE=<commit>: the same benchmarks built from a worktree of that commit (under target/ab/,
# with this tree's benches/), run in alternation with this tree's, a baseline column and the
# ratio new / baseline; about 20 min. QUICK=1: one round of short criterion settings and the
# whole runs on 2 threads only (a few minutes). BENCH_ARGS go to criterion (default
# "--sample-size 20 --warm-up-time 1 --measurement-time 3"), ROUNDS the rounds; BENCH_FILTER
# selects cases by regex.
bench:
	$(PYTHON) benches/bench.py $(if $(BASELINE),--baseline "$(BASELINE)") $(if $(QUICK),--quick) \
	  $(if $(ROUNDS),--rounds $(ROUNDS)) --bench-args="$(BENCH_ARGS)" --filter="$(BENCH_FILTER)"

# docs/results/benchmarks.md again from the raw results of the last `make bench` (out/bench/).
bench-report:
	$(PYTHON) benches/report.py --results out/bench --out docs/results/benchmarks.md

# The memory estimate that scene validation refuses scenes by, against the measured peak of
# `check` and of a run's first steps at 50, 100 and 300 loops: docs/results/memory.md. The
# 300-loop run with contact needs about 20 GiB and some 20 minutes.
memory-check:
	$(CARGO) build --release -p origami-fpm-diagnostics --bin memory-check
	{ echo "Regenerated by \`make memory-check\` on $$(date -u +%F) at commit $$(git rev-parse --short HEAD), on $$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs) ($$(nproc) cores)."; \
	  echo; echo "# Memory: the estimate against the measured peak"; echo; \
	  echo "Scene validation refuses a Resch scene whose estimate (\`pattern::resch::estimated_bytes\`) exceeds the memory available. Each figure below is the peak resident memory of a child process of its own: \`check\` (load and compile) and a run's setup plus five steps, with contact \`auto\` and \`off\`."; \
	  echo; echo '```'; ./target/release/memory-check 50 100 300; echo '```'; } > docs/results/.memory.md.tmp
	mv docs/results/.memory.md.tmp docs/results/memory.md

# The HTML view in headless Chromium: the README's screenshot of the 3-loop run's view
# (docs/figures/resch-3-view.png), and the size and open time of the view of an 8-loop
# paper-regime run to rest against their targets (10 MB, 3 s): docs/results/view.md, the pages
# in out/view-check/. About 2 min; fails if a target is missed.
view-check:
	./tools/install-chromium.sh
	$(PYTHON) -m venv $(VENV)
	$(call PIP_INSTALL,$(VENV)) ".[browser]"
	$(VENV)/bin/python tools/view_check.py --figure docs/figures/resch-3-view.png --out docs/results/view.md

# The speed-accuracy study: docs/results/tradeoff.{md,csv,svg}.
tradeoff:
	$(CARGO) build --release -p origami-fpm-cli
	./target/release/origami-fpm tradeoff --loops 3 --loops 8 --out docs/results

# The implicit method against the explicit one on the paper's Resch scene: 3, 4, 6 and 8 loops,
# Y neutral angles 60°, 104.05° and 120°, contact off and auto, each case's two runs to rest
# on one thread, timed in 3 alternating rounds (each method's fastest counts):
# docs/results/implicit.{md,csv} (about 20 minutes).
implicit-matrix:
	$(CARGO) build --release -p origami-fpm-diagnostics --bin implicit-matrix
	./target/release/implicit-matrix --out docs/results

# Where a contact step's time goes (list builds, selection, hinges, pair checks, events), its
# counts, and the pairs any exact detection must test, in the step benchmarks' windows on one
# thread: docs/results/contact-cost.md (about 3 min). The core is built with the `contact-probe`
# counters for this program only (cargo keeps that build apart from the others).
contact-cost:
	$(CARGO) build --release -p origami-fpm-diagnostics --features contact-probe --bin contact-cost
	./target/release/contact-cost --out docs/results

# The inverse design on analytic targets (domes, cylinder, saddle, Gaussian bump on 4 and 6
# loops) beside the best uniform program for each: docs/results/design.{md,json} (about 20 min).
design-study:
	$(CARGO) build --release -p origami-fpm-cli
	./target/release/origami-fpm design-study --loops 4 --loops 6 --out docs/results

# The design examples' figures (plot.design of examples/design/planted.toml and dome.toml):
# docs/figures/design-{planted,dome}-4.png.
design-figures:
	$(PYTHON) -m venv $(VENV)
	$(call PIP_INSTALL,$(VENV)) ".[plot]"
	$(VENV)/bin/python examples/design/figures.py examples/design/planted.toml docs/figures/design-planted-4.png
	$(VENV)/bin/python examples/design/figures.py examples/design/dome.toml docs/figures/design-dome-4.png

# The Python API reference, from the package's docstrings, as HTML in out/api/ (pdoc, installed
# into $(VENV) with the `docs` extra). The package's __all__ lists its functions and classes, so
# its public submodules (plot, types, ...) are named too.
PY_MODULES = origami_fpm $(patsubst %.py,origami_fpm.%,$(notdir $(wildcard python/origami_fpm/[a-z]*.py)))
docs:
	$(PYTHON) -m venv $(VENV)
	$(call PIP_INSTALL,$(VENV)) ".[docs]"
	$(VENV)/bin/python -m pdoc --docformat google --output-directory out/api $(PY_MODULES)

# The paper's figures (Figs. 4-8, 10, 11, 13) as PNGs in docs/figures/paper/, each drawn from a
# state the independent penetration check (the penetration-count diagnostic) finds
# penetration-free, and the page that presents them, docs/results/paper-reproduction.md.
paper-figures:
	$(CARGO) build --release -p origami-fpm-diagnostics --bin penetration-count
	$(PYTHON) -m venv $(VENV)
	$(call PIP_INSTALL,$(VENV)) ".[plot]"
	$(VENV)/bin/python examples/paper/figures.py docs/figures/paper docs/results/paper-reproduction.md
