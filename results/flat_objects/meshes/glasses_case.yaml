mass: 0.080
notes: a glasses case as a scan of it lying down (no underside), 155 x 58 x 34 mm; the scan is 29 mm tall
