#!/bin/sh
# Regenerate the README's pictures (docs/figures/) with the CLI, from a checkout.
set -e
FSMRAC=${FSMRAC:-.venv/bin/fsmrac}
out=docs/figures
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
$FSMRAC run configs/challenge.yaml --out "$tmp/run" --no-progress > /dev/null
cp "$tmp/run/challenge_disturbance.png" "$tmp/run/challenge_weights.png" "$out/"
for f in mfc_challenge_step mrac_challenge_step fsmrac_challenge_step fsmrac_challenge_step_as_written; do
  $FSMRAC run "configs/$f.yaml" --out "$tmp/cmp" --no-plots --no-progress > /dev/null || true  # one diverges
done
$FSMRAC compare "$tmp"/cmp/*.h5 --out "$out/compare.png" --title "challenging case, step command" > /dev/null
$FSMRAC sweep configs/sweeps/actuator_sample_time.yaml --out "$tmp/sweep" --no-progress > /dev/null
cp "$tmp/sweep/map_actuator_omega_sample_time.png" "$tmp/sweep/rms_error_deg_vs_sample_time.png" "$out/"
$FSMRAC analyze configs/challenge.yaml --out "$tmp/analysis" > /dev/null
cp "$tmp/analysis/fig_2_5.png" "$out/"
echo "wrote $out"
