# The project's commands, in one place. CI runs `make test` (.ci/run).
CARGO ?= cargo
SHELL := /bin/bash

.PHONY: demo test bench

# Build everything (optimized) and run an example unfolding: the paper's 3-loop Fig. 6 run.
demo:
	$(CARGO) build --release --workspace
	mkdir -p out
	./target/release/origami-fpm check examples/resch-3-paper.toml
	./target/release/origami-fpm run examples/resch-3-paper.toml --summary out/resch-3-paper.json
	./target/release/origami-fpm pattern resch --loops 3 --svg out/resch-3-pattern.svg

# Every test: formatting, lints as errors, docs as errors, and the Rust suites, optimized.
test:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --release --no-deps --workspace
	set -o pipefail; $(CARGO) test --release --workspace 2>&1 | tee .test.log
	@awk '/^test result:/ {p += $$4; f += $$6} END {printf "tests: %d passed, %d failed\n", p, f}' .test.log
	@rm -f .test.log

# Criterion benchmarks of one time step (1-, 3-, 8-loop Resch).
bench:
	$(CARGO) bench --bench step
