#!/usr/bin/env bash
# Set up and go: `bash scripts/dev.sh serve` runs the main job (the web trainer),
# `bash scripts/dev.sh test` the whole test suite (lint, types, layering, tests); `demo` runs the
# headless demo. Each creates .venv on first use, with only Python 3.11+ and pip needed on the
# machine, and installs what its job needs (the core, the trainer's extra, or everything).
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
venv() {
  if [ ! -x .venv/bin/python ]; then
    "$PY" -m venv .venv
    .venv/bin/python -m pip install --quiet --upgrade pip
  fi
  # Reinstall when the project definition changed since the last install.
  local stamp=".venv/.hitab-${1:-core}-$(sha1sum pyproject.toml | cut -c1-12)"
  if [ ! -e "$stamp" ]; then
    if [ -n "$1" ]; then
      .venv/bin/python -m pip install --quiet -e ".[$1]"
    else
      .venv/bin/python -m pip install --quiet -e .
    fi
    touch "$stamp"
  fi
}

cmd=${1:-serve}
shift || true
case "$cmd" in
  serve)
    venv app
    exec .venv/bin/hitab serve "$@"
    ;;
  demo)
    venv ""
    exec .venv/bin/hitab demo "$@"
    ;;
  test)
    venv test
    # The browser tests drive Debian's Chromium (never a browser downloaded at run time).
    if [ ! -x /usr/bin/chromium ]; then
      if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
      else
        echo "note: /usr/bin/chromium is missing and cannot be installed here; browser tests will be skipped" >&2
      fi
    fi
    .venv/bin/ruff check src tests benchmarks
    .venv/bin/ruff format --check src tests benchmarks
    .venv/bin/mypy
    .venv/bin/lint-imports --no-cache  # the layering rule (docs/architecture.md)
    exec .venv/bin/python -m pytest -n auto "$@"
    ;;
  *)
    echo "usage: bash scripts/dev.sh serve|demo|test [args...]" >&2
    exit 2
    ;;
esac
