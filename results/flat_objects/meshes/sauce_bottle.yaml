mass: 0.200
notes: a sauce bottle on its side, 170 mm long, 38 mm body
