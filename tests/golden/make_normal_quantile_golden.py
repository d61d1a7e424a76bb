"""Golden values of the standard normal quantile for seatopt's normal_quantile test
(src/study/distribution.rs): scipy.special.ndtri (Cephes), printed with 17 significant digits.

    python3 tests/golden/make_normal_quantile_golden.py > tests/golden/normal_quantile_golden.csv
"""
import numpy as np
from scipy.special import ndtri

ps = [1e-300, 1e-100, 1e-20, 1e-12, 3e-7, 1e-4, 0.0013, 0.02, 0.07, 0.075, 0.2, 0.4999, 0.5,
      0.61, 0.925, 0.93, 0.975, 0.999, 1 - 1e-9, 1 - 2 ** -52]
print("p,quantile")
for p in ps:
    print(f"{p!r},{float(ndtri(p))!r}")
