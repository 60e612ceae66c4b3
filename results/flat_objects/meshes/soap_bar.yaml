mass: 0.110
notes: a bar of soap, 90 x 60 x 28 mm
