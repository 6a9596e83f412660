# Two entry points, both self-provisioning on a fresh clone (see README "Why make"):
#   make demo   run the two-link learning demo
#   make test   run the whole test suite
PY ?= python3
CARGO ?= cargo
DEMO_OUT ?= out/two_link

.PHONY: demo test mujoco peers lint bench ci dist test-slurm python render soak suite suite-check suite-tune no-mujoco-check report-check

mujoco:
	@command -v $(PY) >/dev/null 2>&1 || { echo "error: python3 is needed to provision MuJoCo; install it (Debian: apt-get install python3 python3-pip)" >&2; exit 2; }
	@$(PY) scripts/fetch_mujoco.py

# The public peer arm models from pinned PyPI wheels, into .deps/ (examples/peers/ and the peer tests use
# them): dm_control's reacher, manipulator and Kinova Jaco (`dm-control`), five ROS arms (`example-robot-data`,
# two of them also with models/robotiq_2f85.urdf attached) and the Franka Kitchen's Panda (`gymnasium-robotics`).
peers:
	@command -v $(PY) >/dev/null 2>&1 || { echo "error: python3 is needed to provision the peer models; install it (Debian: apt-get install python3 python3-pip)" >&2; exit 2; }
	@$(PY) scripts/fetch_peers.py

demo: mujoco
	$(CARGO) run --release -p ilnn-cli -- run examples/two_link.toml --out $(DEMO_OUT) --force

# After the workspace's tests: the tarball from the release binary they built (nothing is compiled again),
# then the build without MuJoCo (its own target folder: its dependencies' features differ, so it shares no
# artifact) side by side with the `render` build (each build's last, single-crate steps leave a core idle) and
# the reports in a headless browser, each one's output kept together; then the Python wheel.
test: mujoco peers
	$(CARGO) test --workspace --exclude ilnn-python --release
	bash scripts/dist.sh --check
	$(MAKE) --no-print-directory -j2 --output-sync=target no-mujoco-check render report-check
	bash scripts/python_check.sh

# ilnn-experiment without its `mujoco` feature (run by `make test`; docs/library.md).
no-mujoco-check:
	bash scripts/no_mujoco_check.sh

# The `render` feature: built, and `ilnn render` run headless on a meshed peer arm (installs Debian's EGL and
# Mesa packages when they are missing).
render: mujoco peers
	bash scripts/render_check.sh

# The report.html pages of a run, a comparison and a suite, opened in a headless browser (installs Debian's
# chromium-headless-shell when missing): no console message, every plot drawn, a screenshot not blank. Needs
# the release binary (`make test` built it).
report-check: mujoco
	bash scripts/report_check.sh

# The Python package: the wheel (maturin, abi3, manylinux) into .deps/wheels-built/, installed and tested on
# every CPython 3.10-3.13 the machine has, each in its own venv under .deps/ (docs/python.md).
python: mujoco peers
	bash scripts/python_check.sh

# A relocatable tarball (bin/ilnn and lib/libmujoco.so side by side, run path $$ORIGIN/../lib) in target/dist/.
dist: mujoco
	bash scripts/dist.sh

# Opt-in: a real single-node Slurm cluster on localhost runs a sharded sweep as a job array (needs root and
# Debian's slurm-wlm and munge, which it installs); see docs/scale-out.md.
test-slurm: mujoco
	bash scripts/slurm_check.sh

# Opt-in: 20,000 trials of the demo with checkpoints; peak memory and checkpoint size after 20,000 trials
# within 10 % of after 1,000 (docs/scale-out.md). About 6 minutes.
soak: mujoco
	$(CARGO) build --release -p ilnn-cli
	$(PY) scripts/soak.py

# Every controller on every arm of examples/suite.toml with defaults (docs/baselines.md's table; about 4
# minutes on 2 cores): out/suite/suite.csv, suite.svg and one run folder per cell. `make test` holds the
# table's rows of four arms (crates/ilnn-cli/tests/suite.rs); `make suite-check` (opt-in) holds every row.
SUITE_OUT ?= out/suite
suite: mujoco peers
	$(CARGO) run --release -p ilnn-cli -- suite examples/suite.toml --out $(SUITE_OUT) --force

lint: mujoco
	$(CARGO) fmt --all -- --check
	$(PY) scripts/check_layers.py --self-test
	$(CARGO) clippy --workspace --all-targets --all-features --release -- -D warnings

bench: mujoco
	$(CARGO) bench --workspace --exclude ilnn-python

# Opt-in: the whole suite against every row of docs/baselines.md's table (about 4 minutes on 2 cores).
suite-check: mujoco peers
	ILNN_FULL_SUITE=1 $(CARGO) test --release -p ilnn-cli --test suite the_suite_gives_the_table

# Opt-in: the whole suite with every controller also over its tuning grid (`ilnn suite --tune`, 423 cells)
# against every tuned row of docs/baselines.md's table (about 25 minutes on 2 cores).
suite-tune: mujoco peers
	ILNN_FULL_SUITE=1 $(CARGO) test --release -p ilnn-cli --test suite the_tuned_suite -- --nocapture
