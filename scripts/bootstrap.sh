#!/usr/bin/env bash
# Installs the dependencies, builds kincal and its Python module, installs the module (so that
# `python3 -c "import kincal"` works in a fresh shell: scripts/install-python.sh), and runs the
# paper's IRB-140 study on built-in data.
# Results: study-irb140-paper/ (summary.txt, study.json, figures fig2..fig5 as PNG and SVG).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DKINCAL_BUILD_BENCHMARKS=OFF -DKINCAL_BUILD_TESTS=OFF
cmake --build build -j"$(nproc)"
bash scripts/install-python.sh build
./build/apps/kincal/kincal study --model irb140-paper --seed 1 --out study-irb140-paper
echo "kincal: the study is in study-irb140-paper/ (start with summary.txt)"
