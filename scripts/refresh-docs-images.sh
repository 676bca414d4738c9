#!/bin/sh
# Refreshes the plot images shown in the README (docs/*.png) from fresh
# validation runs of the I-beam (planar) and the cup (polyhedral).
#
# Needs: a Rust toolchain, and rsvg-convert (Debian: apt-get install
# librsvg2-bin) to render the SVG plots to PNG.
#
#   sh scripts/refresh-docs-images.sh
set -eu
cd "$(dirname "$0")/.."
command -v rsvg-convert >/dev/null || {
    echo "rsvg-convert not found (apt-get install librsvg2-bin)" >&2
    exit 2
}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cargo build --release --bin validate
for s in i-beam cup; do
    "${CARGO_TARGET_DIR:-target}/release/validate" "scenarios/$s.toml" --out "$out" --record --recordings "$out/rec" >/dev/null
    for plot in escape-rate placements; do
        rsvg-convert --background-color=white "$out/$s/$plot.svg" -o "docs/$s-$plot.png"
        echo "docs/$s-$plot.png"
    done
done
# The frame strip of one recorded I-beam escape.
rsvg-convert --background-color=white "$out/rec/i-beam/seed-1.svg" -o docs/recording-frame.png
echo docs/recording-frame.png
