#!/usr/bin/env bash
# The report of the castle demonstration, as a headless Chromium shows it:
# writes docs/img/report.png. Needs Debian's chromium (apt-get install chromium).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d)
.venv/bin/apo-kb run scenes/papers/001_castle/demonstration.yaml --report "$out" > /dev/null
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$out/chromium" --window-size=1280,2400 \
  --screenshot=docs/img/report.png "file://$out/report.html" 2> /dev/null
echo "wrote docs/img/report.png"
