#!/usr/bin/env bash
# Table 7.1 on the PyBullet push world: collect, train three forward models, run the
# campaign, write the table. Run from the repository root; ~6 minutes on one core.
# OUT (default results/push_table7_1) is where the data, models, store and table go; with
# another OUT the campaign config is copied there with its model paths pointing at OUT
# (e.g. OUT=runs/push_table7_1 to keep a clean tree while it runs, then copy the results).
set -euo pipefail
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 MPLBACKEND=Agg
M=${MANTRA:-.venv/bin/mantra}
OUT=${OUT:-results/push_table7_1}
mkdir -p "$OUT/models"
CFG=configs/push_table7_1_collect.yaml
CAMPAIGN=configs/campaign_push_table7_1.yaml
if [ "$OUT" != results/push_table7_1 ]; then
  sed "s#results/push_table7_1/models#$OUT/models#g" $CAMPAIGN > "$OUT/campaign_push_table7_1.yaml"
  CAMPAIGN=$OUT/campaign_push_table7_1.yaml
fi
$M push collect --config $CFG -n 300 --seed 0 -o "$OUT/models/data.npz"
for model in physics emdn gp; do
  $M push train "$OUT/models/data.npz" --model $model --config $CFG --seed 0 -o "$OUT/models/$model.npz"
done
rm -f "$OUT/store.sqlite"
$M campaign run $CAMPAIGN --store "$OUT/store.sqlite"
$M push table "$OUT/store.sqlite" -o "$OUT"
# the E-MDN with the thesis' target (eq. 7.3: the next position), beside the default
$M push train "$OUT/models/data.npz" --model emdn --config $CFG --seed 0 \
  --params '{"next_state_dims": [0, 1]}' -o "$OUT/models/emdn_next_state.npz"
NEXT_CAMPAIGN=configs/campaign_push_table7_1_next_state.yaml
if [ "$OUT" != results/push_table7_1 ]; then
  sed "s#results/push_table7_1/models#$OUT/models#g" $NEXT_CAMPAIGN \
    > "$OUT/campaign_push_table7_1_next_state.yaml"
  NEXT_CAMPAIGN=$OUT/campaign_push_table7_1_next_state.yaml
fi
mkdir -p "$OUT/next_state"
rm -f "$OUT/next_state/store.sqlite"
$M campaign run $NEXT_CAMPAIGN --store "$OUT/next_state/store.sqlite"
$M push table "$OUT/next_state/store.sqlite" -o "$OUT/next_state"
# the example runs (E-MDN from pose 1 in PyBullet, and the same model driving SAPIEN) and
# Fig. 7.4 (the lesioned collection, an E-MDN on it, both models' uncertainty maps)
$M push run --config $CFG --model-file "$OUT/models/emdn.npz" -o "$OUT/example_run"
$M push run --config $CFG --model-file "$OUT/models/emdn.npz" -o "$OUT/example_run_sapien" \
  --backend sapien --no-viewer
mkdir -p "$OUT/fig7_4"
$M push collect --config $CFG -n 300 --seed 0 --lesion 0.1,0.1,0.15 -o "$OUT/fig7_4/data_lesioned.npz"
$M push train "$OUT/fig7_4/data_lesioned.npz" --model emdn --config $CFG --seed 0 \
  -o "$OUT/fig7_4/emdn_lesioned.npz"
$M push heatmap "$OUT/fig7_4/emdn_lesioned.npz" --data "$OUT/fig7_4/data_lesioned.npz" \
  --lesion 0.1,0.1,0.15 -o "$OUT/fig7_4/fig7_4_emdn_lesioned.png"
$M push heatmap "$OUT/models/emdn.npz" --data "$OUT/models/data.npz" \
  --lesion 0.1,0.1,0.15 -o "$OUT/fig7_4/fig7_4_emdn_full.png"
# Fig. 7.4 with the thesis' target (eq. 7.3: the next position x_{t+1}, not its change) and
# the lesion in numbers for both targets
NEXT='{"next_state_dims": [0, 1]}'
$M push train "$OUT/fig7_4/data_lesioned.npz" --model emdn --config $CFG --seed 0 \
  --params "$NEXT" -o "$OUT/fig7_4/emdn_next_state_lesioned.npz"
$M push train "$OUT/models/data.npz" --model emdn --config $CFG --seed 0 \
  --params "$NEXT" -o "$OUT/fig7_4/emdn_next_state_full.npz"
$M push heatmap "$OUT/fig7_4/emdn_next_state_lesioned.npz" --data "$OUT/fig7_4/data_lesioned.npz" \
  --lesion 0.1,0.1,0.15 -o "$OUT/fig7_4/fig7_4_emdn_next_state_lesioned.png"
PY=${PYTHON:-.venv/bin/python}
$PY scripts/fig7_4_lesion.py --disc 0.1,0.1,0.15 -o "$OUT/fig7_4/lesion.md" \
  --pair "change (default)" "$OUT/fig7_4/emdn_lesioned.npz" "$OUT/models/emdn.npz" \
  --pair "next state (eq. 7.3)" "$OUT/fig7_4/emdn_next_state_lesioned.npz" "$OUT/fig7_4/emdn_next_state_full.npz"
# the same lesioned maps of the position's sd alone (m), without theta's
for t in emdn_lesioned emdn_next_state_lesioned; do
  $M push heatmap "$OUT/fig7_4/$t.npz" --data "$OUT/fig7_4/data_lesioned.npz" \
    --lesion 0.1,0.1,0.15 --quantity position -o "$OUT/fig7_4/fig7_4_${t}_position.png"
done
