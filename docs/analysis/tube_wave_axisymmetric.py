"""Cross-check of `analytic::tube_wave` (docs/fsi.md, "The tube wave"): the same axisymmetric wall (Q1
linear elastodynamics in displacement, weight r, both rings clamped, the outer surface free),
but the fluid's pressure Laplacian discretised with Q1 elements on the lumen instead of
tube_wave's exact sine series: ∇²p = 0, p = P at x = 0, p = 0 at x = L, ∂p/∂r = −ρ ü_r on the
lumen. Newmark average acceleration; a pressure step at t = 0. Prints the outer wall's
half-peak arrival at 1–4 cm and the fitted speed.

    pip install scipy
    python3 docs/analysis/tube_wave_axisymmetric.py [dx [layers [dt [rho_s]]]]

Environment: LEN (tube length, 0.07 m), NU, B (outer radius), E; MODE = hold (every wall
node's axial motion held), noaxialmass (the wall's axial inertia dropped), freeinlet (the
inlet ring left free); TEND with LEN = 0.1 prints the lumen volume's maxima instead (the
half-wave resonance). Figures: 7.308 m/s at 5e-4 4 1e-5, 7.287 m/s at 2.5e-4 8 1e-5.
"""
import sys, os
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import scipy.linalg as sla

a, b, L, E, nu, rho, P = 0.01, float(os.environ.get("B", 0.012)), float(os.environ.get("LEN", 0.07)), float(os.environ.get("E", 1e6)), float(os.environ.get("NU", 0.3)), 1000.0, 1333.2
dx = float(sys.argv[1]) if len(sys.argv) > 1 else 5e-4
nrw = int(sys.argv[2]) if len(sys.argv) > 2 else 4
dt = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-5
rho_s = float(sys.argv[4]) if len(sys.argv) > 4 else 1000.0
t_end = float(os.environ.get('TEND', 7e-3))
MODE = os.environ.get('MODE', '')
nx = int(round(L / dx))
xs = np.linspace(0, L, nx + 1)
# fluid radial grid: uniform at dx near the wall is what matters; use uniform dr = a/nrf
nrf = max(8, int(round(a / dx)))
rf = np.linspace(0, a, nrf + 1)
rw = np.linspace(a, b, nrw + 1)
lam = E * nu / ((1 + nu) * (1 - 2 * nu))
mu = E / (2 * (1 + nu))
g = np.array([-1, 1]) / np.sqrt(3)


def q1(xi, eta):
    N = 0.25 * np.array([(1 - xi) * (1 - eta), (1 + xi) * (1 - eta), (1 + xi) * (1 + eta), (1 - xi) * (1 + eta)])
    dN = 0.25 * np.array([[-(1 - eta), -(1 - xi)], [(1 - eta), -(1 + xi)], [(1 + eta), (1 + xi)], [-(1 + eta), (1 - xi)]])
    return N, dN


def grid_elems(nxe, nre):
    idx = lambda i, j: j * (nxe + 1) + i  # node (x index i, r index j)
    els = []
    for j in range(nre):
        for i in range(nxe):
            els.append([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)])
    return np.array(els), idx


# ---- fluid Laplacian (weight r)
ef, idf = grid_elems(nx, nrf)
Xf = np.array([[xs[i], rf[j]] for j in range(nrf + 1) for i in range(nx + 1)])
nf = len(Xf)
rows, cols, vals = [], [], []
for e in ef:
    xe = Xf[e]
    ke = np.zeros((4, 4))
    for xi in g:
        for et in g:
            N, dN = q1(xi, et)
            J = dN.T @ xe
            dNx = dN @ np.linalg.inv(J).T
            r = N @ xe[:, 1]
            ke += dNx @ dNx.T * r * np.linalg.det(J)
    for p in range(4):
        for q in range(4):
            rows.append(e[p]); cols.append(e[q]); vals.append(ke[p, q])
Lf = sp.csr_matrix((vals, (rows, cols)), shape=(nf, nf))

# ---- wall elasticity and mass (weight r); dofs 2*n + (0: u_x, 1: u_r)
ew, idw = grid_elems(nx, nrw)
Xw = np.array([[xs[i], rw[j]] for j in range(nrw + 1) for i in range(nx + 1)])
nw = len(Xw)
D = np.array([[lam + 2 * mu, lam, lam, 0], [lam, lam + 2 * mu, lam, 0], [lam, lam, lam + 2 * mu, 0], [0, 0, 0, mu]])
rows, cols, kv, mv = [], [], [], []
for e in ew:
    xe = Xw[e]
    ke = np.zeros((8, 8)); me = np.zeros((8, 8))
    for xi in g:
        for et in g:
            N, dN = q1(xi, et)
            J = dN.T @ xe
            dNx = dN @ np.linalg.inv(J).T
            r = N @ xe[:, 1]
            w = r * np.linalg.det(J)
            B = np.zeros((4, 8))  # eps_xx, eps_rr, eps_tt, gamma_xr
            for k in range(4):
                B[0, 2 * k] = dNx[k, 0]
                B[1, 2 * k + 1] = dNx[k, 1]
                B[2, 2 * k + 1] = N[k] / r
                B[3, 2 * k] = dNx[k, 1]
                B[3, 2 * k + 1] = dNx[k, 0]
            ke += B.T @ D @ B * w
            Nm = np.zeros((2, 8)); Nm[0, 0::2] = N if MODE != 'noaxialmass' else 0; Nm[1, 1::2] = N
            me += rho_s * Nm.T @ Nm * w
    dofs = np.ravel([[2 * n, 2 * n + 1] for n in e])
    for p in range(8):
        for q in range(8):
            rows.append(dofs[p]); cols.append(dofs[q]); kv.append(ke[p, q]); mv.append(me[p, q])
K = sp.csr_matrix((kv, (rows, cols)), shape=(2 * nw, 2 * nw)).toarray()
M = sp.csr_matrix((mv, (rows, cols)), shape=(2 * nw, 2 * nw)).toarray()

# ---- interface coupling G[fluid node, wall dof u_r] = a ∫ φ ψ dx (both grids share xs)
G = sp.lil_matrix((nf, 2 * nw))
for i in range(nx):
    h = xs[i + 1] - xs[i]
    m1 = a * h / 6 * np.array([[2, 1], [1, 2]])
    fn = [idf(i, nrf), idf(i + 1, nrf)]
    wn = [idw(i, 0), idw(i + 1, 0)]
    for p in range(2):
        for q in range(2):
            G[fn[p], 2 * wn[q] + 1] += m1[p, q]
G = G.tocsr()

# Dirichlet pressure at x = 0 (P) and x = L (0)
pD0 = np.array([idf(0, j) for j in range(nrf + 1)])
pDL = np.array([idf(nx, j) for j in range(nrf + 1)])
Dset = np.concatenate([pD0, pDL])
Fset = np.setdiff1d(np.arange(nf), Dset)
pD = np.zeros(nf); pD[pD0] = 1.0  # unit inlet pressure
LFF = Lf[Fset][:, Fset].tocsc()
lu = spla.splu(LFF)
GF = G[Fset]
# p_F = -rho LFF^-1 GF ü - LFF^-1 LFD pD P(t)
wall_ur_cols = np.unique(GF.nonzero()[1])
Sol = lu.solve(GF[:, wall_ur_cols].toarray())
Ma = np.zeros_like(M)
Ma[np.ix_(wall_ur_cols, wall_ur_cols)] = rho * (GF[:, wall_ur_cols].T @ Sol)
p_unit = np.zeros(nf)
p_unit[Fset] = -lu.solve(Lf[Fset][:, Dset] @ pD[Dset])
p_unit[Dset] = pD[Dset]
f_unit = G.T @ p_unit  # wall force per unit inlet pressure (static part)

# clamped rings: wall nodes at x = 0 and x = L
fixed = []
for j in range(nrw + 1):
    for i in ((nx,) if MODE == 'freeinlet' else (0, nx)):
        n = idw(i, j)
        fixed += [2 * n, 2 * n + 1]
if MODE == 'hold':
    fixed += [2 * n for n in range(nw)]
free = np.setdiff1d(np.arange(2 * nw), fixed)
Mt = (M + Ma)[np.ix_(free, free)]
Kt = K[np.ix_(free, free)]
ft = f_unit[free] * P
beta, gam = 0.25, 0.5
A_eff = Mt / (beta * dt * dt) + Kt
lu_eff = sla.lu_factor(A_eff)
u = np.zeros(len(free)); v = np.zeros_like(u); acc = np.zeros_like(u)
# start: at t = 0+ the step load: initial acceleration from M ü = f
acc = sla.solve(Mt, ft, assume_a='sym') if MODE != 'noaxialmass' else np.zeros(len(free))
stations = [0.01, 0.02, 0.03, 0.04]
outer = [idw(int(round(s / dx)), nrw) for s in stations]
pos = {d: k for k, d in enumerate(free)}
out_dofs = [pos[2 * n + 1] for n in outer]
ts, ser, vol = [0.0], [[0.0] * 4], [0.0]
nsteps = int(round(t_end / dt))
for k in range(nsteps):
    up = u + dt * v + dt * dt * (0.5 - beta) * acc
    vp = v + dt * (1 - gam) * acc
    rhs = ft + Mt @ (up / (beta * dt * dt))
    u = sla.lu_solve(lu_eff, rhs)
    acc_new = (u - up) / (beta * dt * dt)
    v = vp + dt * gam * acc_new
    acc = acc_new
    ts.append((k + 1) * dt); ser.append([u[d] for d in out_dofs]); vol.append(G.T[:, 0].T @ np.zeros(2*nw) if False else sum(u[pos[2*idw(i,0)+1]] for i in range(1,nx)) * dx)
ts = np.array(ts); ser = np.array(ser); vol = np.array(vol)
if os.environ.get('TEND'):
    mx=[ts[i] for i in range(1,len(vol)-1) if vol[i]>vol[i-1] and vol[i]>=vol[i+1] and vol[i] > 0.5*vol.max()]
    print('volume maxima', np.round(np.array(mx)*1e3,2)); sys.exit()
arr = []
for j, s in enumerate(stations):
    uu = ser[:, j]; pk = np.argmax(uu); half = 0.5 * uu[pk]
    i = np.argmax(uu >= half)
    t = ts[i - 1] + (half - uu[i - 1]) / (uu[i] - uu[i - 1]) * (ts[i] - ts[i - 1])
    arr.append(t)
    print(f"x {s:.2f}: peak {uu[pk]*1e6:.1f} um at {ts[pk]*1e3:.2f} ms, half at {t*1e3:.3f} ms")
arr = np.array(arr)
c = np.polyfit(arr, stations, 1)[0]
C = a / (E * (b * b - a * a)) * ((1 - nu) * a * a + (1 + nu) * b * b)
c0 = np.sqrt(a / (2 * rho * C))
print(f"dx {dx:g} nrw {nrw} dt {dt:g} rho_s {rho_s:g}: wall dofs {2*nw}, fluid {nf}; speed {c:.3f} m/s ({100*(c/c0-1):+.1f}% of {c0:.3f}); pairwise {np.round(np.diff(stations)/np.diff(arr),3)}")
