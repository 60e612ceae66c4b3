#!/usr/bin/env bash
# Table 7.1 on the PyBullet push world: collect, train three forward models, run the
# campaign, write the table. Run from the repository root; ~6 minutes on one core.
set -euo pipefail
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 MPLBACKEND=Agg
M=${MANTRA:-.venv/bin/mantra}
OUT=results/push_table7_1
mkdir -p $OUT/models
CFG=configs/push_table7_1_collect.yaml
$M push collect --config $CFG -n 300 --seed 0 -o $OUT/models/data.npz
for model in physics emdn gp; do
  $M push train $OUT/models/data.npz --model $model --config $CFG --seed 0 -o $OUT/models/$model.npz
done
rm -f $OUT/store.sqlite
$M campaign run configs/campaign_push_table7_1.yaml --store $OUT/store.sqlite
$M push table $OUT/store.sqlite -o $OUT
