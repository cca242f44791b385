#!/usr/bin/env bash
# Regenerates every dataset of this directory (samples and manifest) with the command its
# manifest records. Run it after a change that is meant to alter synthetic data; the test
# BundledDatasets.RegenerateByteIdentical fails until the committed files match again.
# Usage: bash data/synthetic/regenerate.sh [path/to/anisofit]   (default: build/anisofit)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
anisofit="$(realpath "${1:-$here/../../build/anisofit}")"
cd "$here"  # manifests record --out as given: a bare file name, so they hold no paths

"$anisofit" synth --model takagi --param a=0.05 --param b=0.25 --param c=1 --param ks=0.91,0.92,0.94 --param kd=0 --design planes --phi-i 0,90 --theta-step 15 --theta-max 75 --scan-step 3 --grazing 150 --noise-rel 0.01 --seed 1 --out brushed_aluminium.csv
"$anisofit" synth --model takagi --param a=0.15 --param b=0.35 --param c=1 --param ks=0.12 --param kd=0.25,0.06,0.04 --design random --count 800 --grazing 50 --noise-rel 0.02 --noise-floor 0.002 --write-sigma --seed 2 --out red_plastic.csv
"$anisofit" synth --model ohira --param p=0.1 --param q=0.3 --param r=1 --param ks=0.6 --param kd=0.05 --design grid --theta-step 15 --phi-step 45 --noise-rel 0.01 --noise-floor 0.001 --write-sigma --seed 3 --out ohira_satin.csv
"$anisofit" synth --model takagi --param a=0.2 --param b=0.2 --param c=1 --param ks=0.4 --param kd=0.1 --design planes --phi-i 0 --theta-step 15 --theta-max 80 --scan-step 5 --noise-photon 1e-4 --seed 4 --out isotropic.csv
