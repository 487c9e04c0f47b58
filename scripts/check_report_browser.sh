#!/usr/bin/env bash
# Checks a `demla compare` report in a real browser, as tests/compare/test_report_browser.cpp
# does for a synthetic one: index.html is copied ALONE into an empty folder and opened from disk
# by headless chromium (Debian package `chromium`); every <img> must have rendered (the report's
# inline script sets data-ok="1" when naturalWidth > 0 and body data-images-ok="<ok>/<total>"),
# no listed figure may be missing (the report's "Figure missing" paragraph), the console must
# stay silent, and the page must hold no http:// or https:// reference.
#
#   scripts/check_report_browser.sh DIR/index.html [SCREENSHOT.png]
#
# The screenshot defaults to DIR/index_screenshot.png. Exit 0: all good; 1: a check failed
# (each failure is printed); 2: bad use or chromium missing (apt-get install chromium).
set -euo pipefail

if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: $0 DIR/index.html [SCREENSHOT.png]" >&2
  exit 2
fi
html=$(readlink -f -- "$1")
if [[ ! -f "$html" ]]; then
  echo "check_report_browser: no file $1" >&2
  exit 2
fi
shot=$(readlink -f -- "${2:-$(dirname -- "$html")/index_screenshot.png}")
if ! command -v chromium >/dev/null 2>&1; then
  echo "check_report_browser: chromium not found (Debian: apt-get install chromium)" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf -- "$work"' EXIT
mkdir "$work/alone"
cp -- "$html" "$work/alone/index.html"
rm -f -- "$shot"

# file:// URL: the path percent-encoded outside the unreserved set.
url=$(python3 -c 'import sys, urllib.parse; print("file://" + urllib.parse.quote(sys.argv[1]))' "$work/alone/index.html")

status=0
timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir="$work/profile" --no-first-run \
  --virtual-time-budget=5000 --window-size=1400,4500 --screenshot="$shot" \
  --enable-logging=stderr --v=0 --dump-dom "$url" >"$work/dom.html" 2>"$work/chromium.log" || {
  echo "check_report_browser: chromium failed (exit $?); its log:" >&2
  grep -v 'dbus' "$work/chromium.log" | tail -n 20 >&2 || true
  exit 1
}

fail() {
  echo "check_report_browser: $*" >&2
  status=1
}

# Every image rendered.
counts=$(grep -o 'data-images-ok="[0-9]*/[0-9]*"' "$work/dom.html" | head -n 1 | sed 's/.*="\(.*\)"/\1/' || true)
if [[ -z "$counts" ]]; then
  fail "the page's script did not run (no data-images-ok on <body>)"
else
  ok=${counts%/*}
  total=${counts#*/}
  [[ "$ok" == "$total" ]] || fail "only $ok of $total figures rendered"
  echo "check_report_browser: $ok of $total figures rendered"
fi
broken=$(grep -o '<img [^>]*>' "$work/dom.html" | grep 'data-ok="0"' | grep -o 'alt="[^"]*"' || true)
[[ -z "$broken" ]] || fail "broken figures: $broken"

# A figure the report lists but could not embed counts as not rendered.
missing=$(grep -c '<p class="missing">' "$html" || true)
[[ "$missing" == 0 ]] || fail "$missing listed figures missing from the report: $(grep -o '<p class="missing">[^<]*' "$html" | sed 's/<p class="missing">//' | tr '\n' ' ')"

# A silent console.
if grep -q ':CONSOLE' "$work/chromium.log"; then
  fail "console messages:"
  grep ':CONSOLE' "$work/chromium.log" >&2
fi

# Self-contained: no network reference, every image a data: URI.
if grep -Eq 'https?://' "$html"; then fail "the page holds an http(s):// reference"; fi
if grep -Eo '<img [^>]*src="[^"]{0,5}' "$html" | grep -vq 'src="data:'; then fail "an <img> is not a data: URI"; fi

if [[ -s "$shot" ]]; then
  echo "check_report_browser: screenshot $shot"
else
  fail "no screenshot written"
fi
exit $status
