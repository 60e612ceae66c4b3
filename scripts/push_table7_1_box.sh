#!/usr/bin/env bash
# Table 7.1 re-run on a rectangular box (issue 25): collect 300 random pushes of the
# 70 x 40 x 30 mm box, train the three forward models, run the campaign (10 trials per cell,
# the thesis' reading of h and eq. 7.8 with a temperature side by side), write the table,
# and the lambda choice on a third start pose. Run from the repository root.
# OUT (default results/push_table7_1/box): with another OUT the campaign configs are copied
# there with their model paths pointing at OUT (OUT=runs/... keeps a clean tree while it runs).
set -euo pipefail
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 MPLBACKEND=Agg
M=${MANTRA:-.venv/bin/mantra}
OUT=${OUT:-results/push_table7_1/box}
mkdir -p "$OUT/models" "$OUT/lambda_choice"
CFG=configs/push_table7_1_box_collect.yaml
CAMPAIGN=configs/campaign_push_table7_1_box.yaml
TUNE=configs/campaign_push_table7_1_box_lambda.yaml
if [ "$OUT" != results/push_table7_1/box ]; then
  for c in $CAMPAIGN $TUNE; do
    sed "s#results/push_table7_1/box/models#$OUT/models#g" $c > "$OUT/$(basename $c)"
  done
  CAMPAIGN=$OUT/$(basename $CAMPAIGN); TUNE=$OUT/$(basename $TUNE)
fi
$M push collect --config $CFG -n 300 --seed 0 -o "$OUT/models/data.npz"
for model in physics emdn gp; do
  $M push train "$OUT/models/data.npz" --model $model --config $CFG --seed 0 -o "$OUT/models/$model.npz"
done
# lambda of eq. 7.8, chosen on a start pose the table does not use
$M campaign run $TUNE --store "$OUT/lambda_choice/store.sqlite"
$M push table "$OUT/lambda_choice/store.sqlite" -o "$OUT/lambda_choice"
$M campaign run $CAMPAIGN --store "$OUT/store.sqlite"
$M push table "$OUT/store.sqlite" -o "$OUT"
