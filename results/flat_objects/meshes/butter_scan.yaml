mass: 0.200
notes: a smaller packet as a scan of it lying down (no underside), 118 x 64 x 29 mm; the scan is 28 mm tall
