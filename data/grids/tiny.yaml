# A 2 x 2 smoke grid (tests, quick runs): forward 45/50 cm, flat and a 10 cm box, 3 trials per cell.
x_cm: [45, 50]
z_cm: [0, 10]
ground: [hard]
max_trials: 3
