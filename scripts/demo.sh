#!/usr/bin/env bash
# The main job: build the FMUs and SSPs, then run the HST boom (beta = 80 deg, zeta = 0; Ko & Kim Fig. 7)
# coupled and uncoupled through the FMUs with the Gauss-Seidel master, and write results and plots.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup_env.sh all
TF=.venv/bin/thermoflutter
STOP=${STOP:-600}
mkdir -p results
$TF build
$TF modes dist/hst_coupled.ssp --count 6 --plot results/modes.png
$TF run dist/hst_coupled.ssp --stop "$STOP" --step 0.1 --set thermal.beta=80deg --set structure.zeta=0 \
    --out results/hst_coupled.csv --log-iterations results/hst_coupled_iterations.csv --plot
$TF run dist/hst_uncoupled.ssp --stop "$STOP" --step 0.1 --set thermal.beta=80deg --set structure.zeta=0 \
    --out results/hst_uncoupled.csv --plot
.venv/bin/python -m thermoflutter.app.compare results/hst_coupled.csv results/hst_uncoupled.csv \
    --title 'HST boom, $\beta = 80^\circ$, $\zeta = 0$: coupled vs uncoupled (cf. Ko & Kim Fig. 7)' \
    --out results/hst_coupled_vs_uncoupled.png

# Ko & Kim Fig. 9: graphite-epoxy booms [30/-30]s and [45/-45]s, beta = 0, zeta = 0
for lay in 30 45; do
  $TF run "dist/gr_ep_${lay}_coupled.ssp" --stop 200 --step 0.1 --set structure.zeta=0 --out "results/gr_ep_${lay}.csv"
done
.venv/bin/python -m thermoflutter.app.compare results/gr_ep_30.csv results/gr_ep_45.csv --labels '$[30/-30]_s$,$[45/-45]_s$' \
    --title 'Graphite-epoxy boom, $\beta = 0$, $\zeta = 0$ (cf. Ko & Kim Fig. 9)' --out results/gr_ep_fig9.png
$TF modes dist/hst_coupled.ssp --spin-sweep 2 --count 4 --plot results/spin_fig4.png > results/spin_fig4.txt
echo "composite (Fig. 9) and spinning (Fig. 4) results in results/"
