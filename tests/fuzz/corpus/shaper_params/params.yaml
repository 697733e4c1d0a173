# Shaper parameters for the offline replay example (the paper's values, Section IV).
fth: 0.5          # N, contact gate threshold
k: 50             # N*s/m, compliance gain (one value for x, y, z, or a list of 3)
ko: 50            # 1/(N*s), latch gain
delta: 1.0        # switching width
switching: quintic
