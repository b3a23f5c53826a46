"""The dissertation's shear-test results (Das, chapter 7), typed in as printed, for comparison."""

# Table 7.1 "Values of Maximum Shear Stresses for Different Vertical Stresses (Two-Dimensional Simulation)":
# material -> ({sigma kPa: peak tau kPa}, tan phi, phi deg)
TABLE_7_1 = {
    "Daytona Beach sand": ({50.0: 27.82, 100.0: 50.29, 150.0: 78.10, 200.0: 101.50}, 0.51, 27.0),
    "Rounded particles": ({50.0: 15.07, 100.0: 33.89, 150.0: 45.91, 200.0: 59.89}, 0.31, 17.2),
}

# Table 7.2 "Values of Maximum Shear Stresses and Internal Friction Angles for Different Particle Arrangements
# (Three-Dimensional Simulation)": material -> assembly -> ({sigma kPa: peak tau kPa}, tan phi, phi deg).
# The table calls the second material "... Particles" (spherical particles, sample #2); table 7.3 "Rounded".
TABLE_7_2 = {
    "Daytona Beach sand": {
        1: ({150.0: 118.04, 200.0: 166.60, 250.0: 199.93}, 0.813, 39.1),
        2: ({150.0: 138.80, 200.0: 197.10, 250.0: 223.80}, 0.929, 42.9),
        3: ({150.0: 139.00, 200.0: 168.20, 250.0: 218.70}, 0.875, 41.2),
    },
    "Rounded particles": {
        1: ({150.0: 82.95, 200.0: 100.04, 250.0: 111.80}, 0.50, 26.6),
        2: ({150.0: 82.09, 200.0: 97.76, 250.0: 104.40}, 0.474, 25.3),
        3: ({150.0: 79.35, 200.0: 92.86, 250.0: 107.90}, 0.467, 25.0),
    },
}

# Table 7.3 "Comparison of Internal Friction Angles Obtained from 2-D and 3-D Simulations":
# material, 2-D simulation, 3-D simulation range, experiments.
TABLE_7_3 = (
    ("Daytona Beach sand", "27.0", "39.1 - 42.9", "37.4"),
    ("Rounded particles", "17.2", "25.0 - 26.6", "24.4 - 27"),
)
