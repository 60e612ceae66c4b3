mass: 0.250
notes: a 250 g packet of butter, 130 x 70 x 32 mm
