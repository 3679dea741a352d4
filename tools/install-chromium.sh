#!/usr/bin/env bash
# Installs the Debian packages `chromium` and `chromium-driver`: the headless browser and the
# WebDriver that the view's browser test (python/tests/test_view.py) and `make view-check`
# drive it with. Does nothing when both are there: the executables CHROMIUM and CHROMEDRIVER
# name (the overrides tools/headless.py takes), else those on PATH. Needs root or sudo; without
# them it says so and, outside CI, leaves the browser test to skip (under CI=true it fails).
set -euo pipefail
# An override that names no executable would make headless.py fail later, and installing the
# packages would not mend it.
for var in CHROMIUM CHROMEDRIVER; do
  path="${!var:-}"
  if [ -n "$path" ] && { [ -d "$path" ] || [ ! -x "$path" ]; }; then
    echo "install-chromium: $var=$path is not an executable file: point it at one, or unset $var to use the Debian package" >&2
    exit 1
  fi
done
found() {
  local browser driver
  browser="${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
  driver="${CHROMEDRIVER:-$(command -v chromedriver || true)}"
  [ -n "$browser" ] && [ -n "$driver" ]
}
if found; then
  exit 0
fi
# sudo resets the environment, so DEBIAN_FRONTEND goes through `env`; a mirror that drops a
# connection is retried rather than failing the whole test run.
APT=(env DEBIAN_FRONTEND=noninteractive apt-get -o Acquire::Retries=3)
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null || ! sudo -n true 2>/dev/null; then
    echo "install-chromium: chromium is not installed, and installing it needs root: apt-get install chromium chromium-driver" >&2
    [ "${CI:-}" = "true" ] && exit 1
    exit 0
  fi
  APT=(sudo -n "${APT[@]}")
fi
"${APT[@]}" update -qq
"${APT[@]}" install -y -qq --no-install-recommends chromium chromium-driver fonts-dejavu-core >/dev/null
if ! found; then
  echo "install-chromium: apt-get installed chromium and chromium-driver, but chromium or chromedriver is still not on PATH" >&2
  exit 1
fi
echo "install-chromium: installed $(chromium --version 2>/dev/null)"
