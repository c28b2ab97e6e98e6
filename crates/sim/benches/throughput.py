"""Reference point for benches/throughput.rs: the same 6-state HIRM closed loop (Mach 0.3
plant of §7.3 at 0.025 s, observer-based LQG controller with unit weights, matched sine
disturbance) stepped sample by sample with numpy/scipy, as a Python user would write it.

Run: python3 crates/sim/benches/throughput.py   (needs numpy and scipy)
"""
import time

import numpy as np
import scipy.linalg as sl

A = np.array([[-0.5430, 0.9826, 0.0], [-1.0674, -0.4144, 0.0], [0.0, 1.0, 0.0]])
B = np.array([[-0.1114], [-3.2599], [0.0]])
C = np.array([[0.0, 0.0, 1.0]])
ts = 0.025
M = np.zeros((4, 4))
M[:3, :3] = A
M[:3, 3:] = B
E = sl.expm(M * ts)
G, H = E[:3, :3], E[:3, 3:]
X = sl.solve_discrete_are(G, H, np.eye(3), np.eye(1))
K = np.linalg.solve(np.eye(1) + H.T @ X @ H, H.T @ X @ G)
Y = sl.solve_discrete_are(G.T, C.T, np.eye(3), np.eye(1))
L = np.linalg.solve(np.eye(1) + C @ Y @ C.T, C @ Y @ G.T).T
Ac = G - H @ K - L @ C


def run(n):
    x = np.array([0.05, 0.0, 0.1])
    xc = np.zeros(3)
    out = np.empty((n, 3))
    for k in range(n):
        y = C @ x
        u = -K @ xc
        xc = Ac @ xc + L @ y
        x = G @ x + H @ (u + 0.01 * np.sin(1.0 * k * ts))
        out[k] = x
    return out


n = 10001
run(n)
reps, t0 = 0, time.perf_counter()
while time.perf_counter() - t0 < 2.0:
    run(n)
    reps += 1
dt = time.perf_counter() - t0
print(f"| numpy loop, HIRM 6 states, discrete plant | {n} | {reps} | {dt / reps * 1e3:.3f} | {n * reps / dt:.3e} |")
