"""The tube wave's half-peak speed in a 1D model with dispersion (docs/fsi.md, "The tube wave").

Not the reference: its slices of wall, each in Lamé equilibrium on its own, miss the thick
wall's two-dimensional dynamics, which slow the front from 8.65 to 7.31 m/s (analytic::tube_wave).

Linear, inviscid, long-wave model of the paper's tube (a = 0.01 m, b = 0.012 m, E = 1e6 Pa,
ν = 0.3, ρ_f = 1000 kg/m³) under a pressure step P at x = 0, the wall clamped there:

    ρ ∂Q/∂t = −A ∂p/∂x,   2πa ∂η/∂t = −∂Q/∂x,   p = K η + m ∂²η/∂t²,

η the lumen's radial displacement, K = 1/C the Lamé stiffness with σ_z = 0 (the long waves then
travel at c0 = √(aK/(2ρ)) = 9.25 m/s, the test's reference), and m = ρ_s a ln(b/a) + ρ a/4 the
wall's radial inertia (u_r ∝ 1/r through the thickness) plus the fluid's (the first term of
I0(ka)/(k I1(ka)) beyond 2/(k²a)): the two effects that disperse a step. Solved on a grid
(p from an elliptic equation each step, η explicitly); the arrival at a station is the first
time η reaches half its largest value in 7 ms, as in solver/tests/fsi_tube.rs, and the speed
the least-squares slope over the stations at 1–4 cm.

    python3 docs/analysis/tube_wave_dispersion.py [ρ_s]
"""
import sys

import numpy as np

a, b, E, nu, rho, P = 0.01, 0.012, 1e6, 0.3, 1000.0, 1333.2
rho_s = float(sys.argv[1]) if len(sys.argv) > 1 else 1000.0
C = a / (E * (b * b - a * a)) * ((1 - nu) * a * a + (1 + nu) * b * b)
K = 1 / C
m = rho_s * a * np.log(b / a) + rho * a / 4
A = np.pi * a * a
c0 = np.sqrt(a * K / (2 * rho))

# Grid to 0.15 m (nothing reaches the far end in 7 ms), p(0) = P, p(L) = 0.
dx, length = 1e-4, 0.15
n = int(round(length / dx)) + 1
N = n - 2
M = (
    np.diag(np.full(N, -2 * A / (rho * dx * dx) - 2 * np.pi * a / m))
    + np.diag(np.full(N - 1, A / (rho * dx * dx)), 1)
    + np.diag(np.full(N - 1, A / (rho * dx * dx)), -1)
)
Minv = np.linalg.inv(M)  # constant: (A/ρ) p_xx − (2πa/m) p = −(2πa K/m) η
dt, t_end, every = 2e-7, 7e-3, 25
stations = [0.01, 0.02, 0.03, 0.04]
at = [int(round(s / dx)) for s in stations]
eta, vel = np.zeros(n), np.zeros(n)
times, series = [], []
for k in range(int(round(t_end / dt)) + 1):
    rhs = -(2 * np.pi * a * K / m) * eta[1:-1]
    rhs[0] -= A / (rho * dx * dx) * P
    p = np.concatenate(([P], Minv @ rhs, [0.0]))
    acc = (p - K * eta) / m
    acc[0] = 0.0  # the clamped ring
    if k % every == 0:
        times.append(k * dt)
        series.append(eta[at].copy())
    vel += dt * acc
    eta += dt * vel
times, series = np.array(times), np.array(series)
arrivals = []
for j, x in enumerate(stations):
    u = series[:, j]
    half = 0.5 * u.max()
    i = int(np.argmax(u >= half))
    t = times[i - 1] + (half - u[i - 1]) / (u[i] - u[i - 1]) * (times[i] - times[i - 1])
    arrivals.append(t)
    print(f"x = {x:.2f} m: peak {u.max() * 1e6:.1f} µm at {times[np.argmax(u)] * 1e3:.2f} ms, half-peak at {t * 1e3:.3f} ms")
arrivals, xs = np.array(arrivals), np.array(stations)
speed = np.sum((arrivals - arrivals.mean()) * (xs - xs.mean())) / np.sum((arrivals - arrivals.mean()) ** 2)
print(f"ρ_s = {rho_s:g} kg/m³: m = {m:.3f} kg/m², c0 = {c0:.3f} m/s, half-peak speed over 1–4 cm {speed:.3f} m/s ({100 * (speed / c0 - 1):+.1f}%)")
