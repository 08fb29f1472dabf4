#!/usr/bin/env bash
# Debian's chromium for the drive report's headless-browser test (test/test_report.py).
# Idempotent: a quick no-op when a chromium is on PATH; installs it with apt-get when missing
# and this runs as root; otherwise says how, and leaves the test to fail with that hint.
set -euo pipefail
if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "ensure_chromium: chromium is missing; install it (as root: apt-get install chromium)" >&2
  exit 0
fi
echo "ensure_chromium: installing Debian's chromium (headless browser for the report test)"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends chromium
