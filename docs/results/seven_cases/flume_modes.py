"""The natural periods of a closed run-up flume (a wall at the paddle, a flat bed, a plane beach)
in linear long-wave theory: (g h eta_x)_x + omega^2 eta = 0, eta_x = 0 at the paddle, the flux
g h eta_x vanishing at the shoreline.  A flume whose mode lies near the wave period resonates
where the paddle's absorption is incomplete.

    python docs/results/seven_cases/flume_modes.py > docs/results/seven_cases/flume_modes.csv
"""
import csv
import math
import sys

import numpy as np

G = 9.81


def periods(depth: float, toe: float, slope: float, count: int = 4, cells: int = 4000) -> list[float]:
    shore = toe + depth / slope
    x = np.linspace(0.0, shore, cells + 1)
    xm = 0.5 * (x[1:] + x[:-1])  # faces between nodes
    h = np.where(xm < toe, depth, depth - slope * (xm - toe))
    dx = x[1] - x[0]
    # finite volumes on the nodes: -(1/dx) [g h_{i+1/2} (eta_{i+1} - eta_i)/dx - g h_{i-1/2} (...)] = omega^2 eta_i
    n = cells + 1
    a = np.zeros((n, n))
    for i in range(n):
        w = 0.5 if i in (0, n - 1) else 1.0  # half cells at both ends
        if i > 0:
            c = G * h[i - 1] / dx**2 / w
            a[i, i] += c
            a[i, i - 1] -= c
        if i < n - 1:
            c = G * h[i] / dx**2 / w
            a[i, i] += c
            a[i, i + 1] -= c
    omega2 = np.sort(np.linalg.eigvals(a).real)
    omega2 = omega2[omega2 > 1e-9][:count]
    return [2.0 * math.pi / math.sqrt(w) for w in omega2]


if __name__ == "__main__":
    out = csv.writer(sys.stdout)
    out.writerow(["case", "T [s]", "bed [m]", "slope", "shoreline x [m]", "mode periods [s]", "nearest / T"])
    for case, T, d, slope in ((1, 4, 2, 0.1), (2, 8, 2, 0.1), (3, 8, 2, 0.2), (4, 8, 2, 1 / 3),
                              (5, 10, 4, 0.1), (6, 10, 4, 0.2), (7, 10, 4, 1 / 3)):
        for toe in ((6, 10) if d == 2 and case == 1 else (6, 14) if d == 2 else (12, 25)):
            p = periods(d, toe, slope, cells=1500)
            near = min(p, key=lambda v: abs(v - T))
            out.writerow([case, T, toe, f"1:{round(1 / slope)}", round(toe + d / slope, 2),
                          " ".join(f"{v:.2f}" for v in p), round(near / T, 3)])
