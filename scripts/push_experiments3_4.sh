#!/usr/bin/env bash
# Experiments 3 and 4 of chapter 7 (issue 25) on the friction-patch world: collect 261
# random pushes with and without the lesion over the patch, train the E-MDN on each
# (M = 10, one hidden layer of 25 units, K = 1; Experiment 1's training: 3000 epochs,
# batch 5, learning rate 0.001, adversarial epsilon 0.005), measure the lesion (Fig. 7.4),
# run the campaign (configs/campaign_push_experiments3_4.yaml) and write the table and
# Figs 7.5-7.6. Run from the repository root.
# OUT (default results/push_experiments3_4): with another OUT the campaign config is copied
# there with its model paths pointing at OUT (OUT=runs/... keeps a clean tree while it runs).
set -euo pipefail
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 MPLBACKEND=Agg
M=${MANTRA:-.venv/bin/mantra}
OUT=${OUT:-results/push_experiments3_4}
mkdir -p "$OUT/models"
CAMPAIGN=configs/campaign_push_experiments3_4.yaml
if [ "$OUT" != results/push_experiments3_4 ]; then
  sed "s#results/push_experiments3_4/models#$OUT/models#g" $CAMPAIGN > "$OUT/$(basename $CAMPAIGN)"
  CAMPAIGN=$OUT/$(basename $CAMPAIGN)
fi
WORLD='{"patch_centre": [0.3, 0.0], "patch_radius": 0.1, "patch_friction": 3.0, "patch_roughness": 1.0, "push_length": 0.02}'
EMDN='{"n_members": 10, "hidden": [25], "n_components": 1, "epochs": 3000, "batch_size": 5, "learning_rate": 0.001, "adversarial_eps": 0.005}'
$M push patch-collect -n 261 --world "$WORLD" --seed 0 -o "$OUT/models/data_full.npz"
$M push patch-collect -n 261 --world "$WORLD" --lesion --seed 0 -o "$OUT/models/data_lesioned.npz"
for d in full lesioned; do
  $M push train "$OUT/models/data_$d.npz" --model emdn --params "$EMDN" --seed 0 \
    -o "$OUT/models/emdn_$d.npz"
  $M push heatmap "$OUT/models/emdn_$d.npz" --data "$OUT/models/data_$d.npz" \
    --lesion 0.3,0,0.1 --extent=-0.1,0.7,-0.3,0.3 --resolution 33 -o "$OUT/fig7_4_emdn_$d.png"
done
$M push lesion-check "$OUT/models/emdn_lesioned.npz" --full "$OUT/models/emdn_full.npz" \
  --world "$WORLD" -o "$OUT/lesion_check.json"
$M campaign run $CAMPAIGN --store "$OUT/store.sqlite"
$M push experiments-table "$OUT/store.sqlite" -o "$OUT" \
  --compare Exp3-thesis-gamma115:Exp3-thesis-gamma0 --compare Exp4-thesis:Exp3-thesis-gamma0 \
  --compare Exp4-beta0.1:Exp3-thesis-gamma0 --compare Exp3-ours-gamma10:Exp3-ours-gamma0 \
  --compare Exp3-synthetic-gamma115:Exp3-synthetic-gamma0 \
  --compare Exp3-fulldata-gamma115:Exp3-fulldata-gamma0
