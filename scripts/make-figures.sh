#!/usr/bin/env bash
# Regenerates the render figures of docs/figures.md (docs/figures/fig10-*.png, fig17-*.png)
# with the built `anisofit render`, and prints the highlight measurement of figure 10.
#
# Usage: bash scripts/make-figures.sh [path/to/anisofit]
#   default binary: $ANISOFIT, else build/anisofit (cmake -S . -B build && cmake --build build)
set -euo pipefail
cd "$(dirname "$0")/.."
anisofit="${1:-${ANISOFIT:-build/anisofit}}"
if [ ! -x "$anisofit" ]; then
  echo "make-figures: no anisofit binary at '$anisofit'; build it first:" >&2
  echo "  cmake -S . -B build && cmake --build build --target anisofit" >&2
  exit 1
fi
out=docs/figures
mkdir -p "$out"
# The EXR files (linear) are not kept in the repository.
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

# Figure 10: brushed cylinder (radius 1, height 1), top brushed in circles, side around the
# circumference; the same light and eye for both models, hx, hy, hz > 0.
# Each model has its own ks so that both fit the display range (the shapes are what matter).
echo "== figure 10: brushed cylinder, model T (left) and model O (right)"
"$anisofit" render --scene cylinder --model takagi,ohira \
  --param a=0.5 b=5 c=40 takagi:ks=0.35 p=5 q=20 r=40 ohira:ks=0.09 kd=0.12 \
  --light 60,0 --view 50,90 --size 320x340 --samples 3 --background 0.1 \
  --captions --mark-alpha \
  --out "$scratch/fig10.exr" --png "$out/fig10-cylinder-takagi-vs-ohira.png"

# Figure 17: plastic spheres brushed straight along x (coloured kd, white ks), viewed from +z,
# light from above right. ks = 0.6 / (2 c) in every cell, so the lobe's peak 2 ks c is 0.6.
sphere=(--scene sphere --model takagi --light 45,60 --view 90,90 --size 240x240 --samples 6
        --background 0.12 --specular-peak 0.6 --captions)
kd=kd=0.45,0.12,0.06
echo "== figure 17, row 1: a = 0.1 ... 0.9, b = 5, c = 40"
"$anisofit" render "${sphere[@]}" --param b=5 c=40 "$kd" --vary a=0.1,0.3,0.5,0.7,0.9 \
  --out "$scratch/row1.exr" --png "$out/fig17-row1-a.png"
echo "== figure 17, row 2: b = 2 ... 10, a = 1, c = 40"
"$anisofit" render "${sphere[@]}" --param a=1 c=40 "$kd" --vary b=2,4,6,8,10 \
  --out "$scratch/row2.exr" --png "$out/fig17-row2-b.png"
echo "== figure 17, row 3: c = 40 ... 120, a = 1, b = 5"
"$anisofit" render "${sphere[@]}" --param a=1 b=5 "$kd" --vary c=40,60,80,100,120 \
  --out "$scratch/row3.exr" --png "$out/fig17-row3-c.png"
