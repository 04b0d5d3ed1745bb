"""gym_parking: a pymunk parking world with surround-view cameras and moving pedestrians (gymnasium env)."""
