mass: 0.120
notes: a TV remote tapering from 50 x 24 to 44 x 19 mm, 180 mm long
