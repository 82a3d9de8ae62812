"""The paper's reported numbers (Tsuji et al., Tables I-IV), for side-by-side comparison in our reports.

Ratios are fractions of the sponge's reference force; contact is the share of time steps pressing.
Table II per sponge: (contact, ratio) averaged over the low, high and sloped tables; "-" cells (the paper
prints no ratio where the mean force had the wrong sign) are None.
"""

SPONGES = ("normal", "s1f1", "s1f2", "s1f3", "s2f1", "s2f2", "s2f3", "s3f1", "s3f2", "s3f3")
TABLE_SURFACES = ("low", "high", "sloped")

# Table II: {method: {sponge: {surface: (contact, ratio)}}}
TABLE2 = {
    "Baseline": {
        "normal": {"low": (0.12, None), "high": (0.32, 0.25), "sloped": (0.24, None)},
        "s1f1": {"low": (0.0, None), "high": (0.32, 0.06), "sloped": (0.12, 0.01)},
        "s1f2": {"low": (0.0, None), "high": (0.12, 0.07), "sloped": (0.12, None)},
        "s1f3": {"low": (0.0, None), "high": (0.16, 0.05), "sloped": (0.12, 0.01)},
        "s2f1": {"low": (0.0, None), "high": (0.40, 0.12), "sloped": (0.12, None)},
        "s2f2": {"low": (0.0, None), "high": (0.20, 0.05), "sloped": (0.12, None)},
        "s2f3": {"low": (0.0, None), "high": (0.20, 0.04), "sloped": (0.12, 0.0)},
        "s3f1": {"low": (0.0, None), "high": (0.20, 0.18), "sloped": (0.12, 0.01)},
        "s3f2": {"low": (0.0, None), "high": (0.20, 0.13), "sloped": (0.12, 0.03)},
        "s3f3": {"low": (0.0, None), "high": (0.44, 0.21), "sloped": (0.24, 0.07)},
    },
    "AC": {
        "normal": {"low": (1.0, 0.54), "high": (1.0, 0.54), "sloped": (1.0, 0.53)},
        "s1f1": {"low": (1.0, 0.26), "high": (1.0, 0.25), "sloped": (1.0, 0.29)},
        "s1f2": {"low": (1.0, 0.26), "high": (1.0, 0.24), "sloped": (1.0, 0.25)},
        "s1f3": {"low": (1.0, 0.25), "high": (1.0, 0.23), "sloped": (1.0, 0.28)},
        "s2f1": {"low": (1.0, 0.47), "high": (1.0, 0.41), "sloped": (1.0, 0.31)},
        "s2f2": {"low": (1.0, 0.39), "high": (1.0, 0.34), "sloped": (1.0, 0.37)},
        "s2f3": {"low": (1.0, 0.35), "high": (1.0, 0.31), "sloped": (1.0, 0.32)},
        "s3f1": {"low": (1.0, 0.61), "high": (1.0, 0.63), "sloped": (1.0, 0.54)},
        "s3f2": {"low": (1.0, 0.56), "high": (1.0, 0.63), "sloped": (1.0, 0.54)},
        "s3f3": {"low": (1.0, 0.59), "high": (1.0, 0.62), "sloped": (1.0, 0.60)},
    },
    "Ours": {
        "normal": {"low": (1.0, 1.10), "high": (1.0, 0.99), "sloped": (1.0, 1.33)},
        "s1f1": {"low": (1.0, 0.80), "high": (1.0, 0.97), "sloped": (1.0, 0.94)},
        "s1f2": {"low": (1.0, 1.34), "high": (1.0, 1.20), "sloped": (1.0, 1.08)},
        "s1f3": {"low": (1.0, 1.24), "high": (1.0, 0.94), "sloped": (1.0, 1.01)},
        "s2f1": {"low": (1.0, 0.82), "high": (1.0, 0.97), "sloped": (1.0, 0.63)},
        "s2f2": {"low": (1.0, 1.15), "high": (1.0, 0.77), "sloped": (1.0, 0.72)},
        "s2f3": {"low": (1.0, 0.85), "high": (1.0, 0.72), "sloped": (1.0, 0.65)},
        "s3f1": {"low": (1.0, 0.97), "high": (1.0, 0.80), "sloped": (1.0, 1.27)},
        "s3f2": {"low": (1.0, 1.05), "high": (1.0, 0.84), "sloped": (1.0, 0.90)},
        "s3f3": {"low": (1.0, 1.23), "high": (1.0, 0.76), "sloped": (1.0, 0.77)},
    },
}
# Table II average rows: {method: {surface or "average": (contact, ratio, std N)}}
TABLE2_AVERAGE = {
    "Baseline": {
        "low": (0.01, 0.0, 0.64),
        "high": (0.26, 0.11, 8.67),
        "sloped": (0.14, 0.01, 3.90),
        "average": (0.14, 0.04, 4.40),
    },
    "AC": {
        "low": (1.0, 0.43, 1.74),
        "high": (1.0, 0.42, 2.26),
        "sloped": (1.0, 0.40, 7.04),
        "average": (1.0, 0.42, 3.68),
    },
    "Ours": {
        "low": (1.0, 1.06, 11.9),
        "high": (1.0, 0.90, 11.8),
        "sloped": (1.0, 0.93, 9.97),
        "average": (1.0, 0.96, 11.2),
    },
}
# Table III (wall, Ours only): {sponge: (contact, ratio, std N)}
TABLE3 = {
    "normal": (1.0, 1.15, 2.92),
    "s1f1": (1.0, 1.04, 17.1),
    "s1f2": (1.0, 1.38, 21.6),
    "s1f3": (1.0, 1.19, 19.5),
    "s2f1": (1.0, 1.20, 19.4),
    "s2f2": (1.0, 1.07, 19.7),
    "s2f3": (1.0, 0.84, 18.4),
    "s3f1": (1.0, 0.87, 13.8),
    "s3f2": (1.0, 0.95, 17.1),
    "s3f3": (1.0, 0.74, 19.2),
}
TABLE3_AVERAGE_RATIO = 1.04
# Table IV: average ratio over {low, high} x {normal, s2f1}
TABLE4 = {
    "layers 1": 1.59,
    "layers 5": 1.52,
    "window 1": 1.82,
    "window 10": 1.70,
    "demos 4": 1.90,
    "demos 12": 1.14,
    "standard": 0.97,
}
# Table I: reference forces (|N|) and std of the human demonstrations
TABLE1 = {
    "normal": (12.6, 5.39),
    "s1f1": (22.8, 8.11),
    "s1f2": (21.4, 7.76),
    "s1f3": (21.3, 10.1),
    "s2f1": (24.1, 12.2),
    "s2f2": (30.0, 15.8),
    "s2f3": (34.3, 15.9),
    "s3f1": (30.9, 9.27),
    "s3f2": (35.2, 12.4),
    "s3f3": (36.7, 10.5),
}
