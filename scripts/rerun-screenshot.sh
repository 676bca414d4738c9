#!/bin/sh
# Refreshes docs/rerun-web-viewer.png: a default I-beam recording opened in
# rerun's web viewer, driven by headless Chromium, 40 s after it loads.
#
# Needs: pip install rerun-sdk==0.36.3 websocket-client; Chromium (Debian:
# apt-get install chromium). Uses ports 9090, 9876 and 9222.
#
#   sh scripts/rerun-screenshot.sh
set -eu
cd "$(dirname "$0")/.."
out=$(mktemp -d)
cargo build --release --bin validate
"${CARGO_TARGET_DIR:-target}/release/validate" scenarios/i-beam.toml --record \
    --out "$out/reports" --recordings "$out/rec" >/dev/null
rerun --web-viewer --serve-web "$out/rec/i-beam/seed-1.rrd" >"$out/rerun.log" 2>&1 &
viewer=$!
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$out/chromium" --enable-unsafe-swiftshader --use-angle=swiftshader \
    --window-size=1600,1000 --remote-debugging-port=9222 about:blank >"$out/chromium.log" 2>&1 &
browser=$!
# The rerun command is a wrapper: stop the viewer it started too.
trap 'pkill -P $viewer 2>/dev/null; kill $browser $viewer 2>/dev/null; wait 2>/dev/null; rm -rf "$out" 2>/dev/null || true' EXIT
sleep 5
python3 scripts/cdp_screenshot.py \
    "http://127.0.0.1:9090?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A9876%2Fproxy" \
    docs/rerun-web-viewer.png 40
