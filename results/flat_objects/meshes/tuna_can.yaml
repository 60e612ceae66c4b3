mass: 0.185
notes: a tuna can standing, 86 mm across, 36 mm tall
