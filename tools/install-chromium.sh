#!/usr/bin/env bash
# Installs the Debian packages `chromium` and `chromium-driver`: the headless browser and the
# WebDriver that the view's browser test (python/tests/test_view.py) and `make view-check`
# drive it with. Does nothing when both are there. Needs root or sudo; without them it says so
# and, outside CI, leaves the browser test to skip (under CI=true it fails).
set -euo pipefail
if command -v chromium >/dev/null && command -v chromedriver >/dev/null; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null || ! sudo -n true 2>/dev/null; then
    echo "install-chromium: chromium is not installed, and installing it needs root: apt-get install chromium chromium-driver" >&2
    [ "${CI:-}" = "true" ] && exit 1
    exit 0
  fi
  SUDO="sudo -n"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends chromium chromium-driver fonts-dejavu-core >/dev/null
command -v chromium >/dev/null && command -v chromedriver >/dev/null
echo "install-chromium: installed $(chromium --version 2>/dev/null)"
