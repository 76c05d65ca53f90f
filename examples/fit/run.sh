#!/usr/bin/env bash
# The worked example of docs/fitting.md, end to end: a synthetic CASI-like scan of rough nickel
# (MBK truth, 3.39/8.0/10.6 um), fitted by MBK with the material's n,k and by Cook-Torrance with a
# power law in lambda; the fits evaluated at LWIR bands beside the truth. Writes into OUT
# (default: a temporary folder) and prints where. The nk file comes from the repository's
# data/nk/ folder (refractiveindex.info, CC0), as in the tests.
#   examples/fit/run.sh [OUT]     (after ./setup.sh build)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
brdf=${BRDF:-$here/../../build/tools/brdf}
out=${1:-$(mktemp -d)}
mkdir -p "$out"
# The model files name their nk file relative to themselves: keep them where they are.
"$brdf" synth --model "$here/truth.toml" --wavelengths-um 3.39,8.0,10.6 --seed 7 --out "$out/scan.csv"
"$brdf" fit --data "$out/scan.csv" --model "$here/mbk_spec.toml" --min-brdf-per-sr 3e-4 \
  --out "$out/fit_mbk.toml" --plot "$out/fit_mbk"
"$brdf" fit --data "$out/scan.csv" --model "$here/ct_spec.toml" --min-brdf-per-sr 3e-4 \
  --out "$out/fit_ct.toml" --plot "$out/fit_ct"
echo "== fit (MBK) at LWIR bands"
"$brdf" eval --model "$out/fit_mbk.toml" --geometry "$here/geometry.csv"
echo "== truth"
"$brdf" eval --model "$here/truth.toml" --geometry "$here/geometry.csv"
echo "example: outputs in $out"
