#!/usr/bin/env bash
# Runs every test of soma: the Rust unit, integration and golden-file tests of the workspace,
# and the peer checks against Pinocchio (Python, PyPI `pin`), and of the exported files against
# Pinocchio, MuJoCo, OpenSim and biorbd (`mujoco`, `opensim`, `biorbd`), and of the Yeadon model
# against the `yeadon` package, which this script
# installs with pinned versions (peers/requirements.txt) into .venv. This is the README's test command;
# .ci/run calls it on a clean clone.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import pinocchio" 2>/dev/null \
   || ! cmp -s peers/requirements.txt .venv/.requirements 2>/dev/null; then
  echo "== installing the peer tools (peers/requirements.txt) into .venv"
  python3 -m venv .venv
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r peers/requirements.txt
  cp peers/requirements.txt .venv/.requirements
fi
export SOMA_PYTHON="$PWD/.venv/bin/python"
export SOMA_REQUIRE_PEERS=1
cargo test --workspace --locked
