mass: 0.060
notes: a box of tea bags lying flat, 150 x 62 x 22 mm
