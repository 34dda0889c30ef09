#!/usr/bin/env bash
# Set up and run the whole test suite (installs Debian's chromium for the browser test when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
if ! command -v chromium >/dev/null 2>&1; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "test: installing Debian's chromium for the browser test" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo "test: chromium not found and cannot be installed (needs root + apt-get); the browser test will skip" >&2
  fi
fi
exec .venv/bin/python -m pytest "$@"
