#!/usr/bin/env python3
"""CasADi + IPOPT reference for apex's trapezoidal lap-time NLP.

The reference problem of ../shared/spec/model.md (point mass, section 8;
single track with the d-q PMS motor and the battery, sections 2-7),
transcribed the way apex transcribes it with `--scheme trapezoidal`, so
that the two solvers solve the same NLP:

- mesh: N = round(L / ds) equal intervals, nodes s_k = k L / N; curvature
  and widths linear in s between the rows of the profile (the output of
  `apex track export`, which holds the source's rows, so that this is exact);
- variables: per node the states without t, then the controls, each divided
  by apex's scale; periodic (the interval after the last node ends at node
  0), Q_b(0) = Q_0 fixed by its bounds;
- trapezoid: X_{k+1} - X_k - h/2 (f_k + f_{k+1}) / scale = 0 for every state
  but t; path constraints at every node; the objective the trapezoid of
  t' + l, which is also t(L) plus the regularisation;
- homotopy: apex's default for the d-q model, qss -> pm -> st-dq-wide ->
  st-dq (the wide stage smooths the one-way efficiencies with eps = 10 kW,
  20 times the spec's 500 W, and is solved to the full tolerance), each
  stage started from the one before with the multipliers of the rows and
  bounds both problems have, at apex's barrier parameters (1e-3 after the
  point mass, 1e-9 after the wide stage) and tolerances (1e-3 for the point
  mass, IPOPT's default 1e-8 for the rest, as apex's defaults).

Prints one line per stage and, with --json, writes the lap time, J,
iterations and wall times. Needs casadi and numpy (requirements.txt).
"""
import argparse
import json
import math
import statistics
import sys
import time

import casadi as ca
import numpy as np

# ---- Parameters: spec section 2 -------------------------------------------
M, H_CG, A, B, IZ, CD = 1050.0, 0.450, 1.150, 1.000, 800.0, 0.378
K_F = K_R = 20.0
MU_F = MU_R = 1.05
R_B, G, W_CAR = 0.60, 9.81, 1.8
P_E_MAX = 125e3
ETA_G = ETA_R = ETA_DC = ETA_I = 0.96
ETA_T, ETA_M = 0.85, 0.95
E_0, Q_MAX, K_B, A_B, B_B, R_BAT = 200.0, 36000.0, 2.0, 10.0, 1.0 / 3600.0, 0.200
I_DIS, I_CHG = 100.0, 50.0
Q_LO, Q_HI, Q_0 = 0.2 * Q_MAX, 0.9 * Q_MAX, 0.5 * Q_MAX
V_DC, POLES, R_S, L_Q, FLUX, IQ_MAX = 1000.0, 6, 0.040, 450e-6, 0.20, 250.0
D_0, D_1, D_2 = 0.4, 1.0e-3, 2.0e-6
TAU = 9.0
EPS = 500.0  # [R8]
WIDE_EPS = 20.0 * EPS  # the wide-smoothing stage
REG = 1e-3  # [R14]
PB_MAX = 35e3  # the protective bound of [R16]

# Bounds apex adds (crates/apex-model/src/bounds.rs): generous, inactive.
U_MIN, U_MAX = 1.0, 100.0
V_MAX, OM_MAX, ALPHA_MAX, DELTA_MAX = 15.0, 5.0, 1.0, 0.5
WD_MAX, J_MAX = 1.0, 50.0
INF = math.inf

L_AXLES = A + B
N_F0, N_R0 = B * M * G / L_AXLES, A * M * G / L_AXLES


def sqrt(x):
    """Square root of a number, a numpy array or a CasADi expression."""
    return np.sqrt(x) if isinstance(x, (float, np.ndarray)) else ca.sqrt(x)


def flow(x, eta, eps):
    """Smooth one-way efficiency (spec section 3)."""
    return x * (0.5 * (eta + 1 / eta) + 0.5 * (eta - 1 / eta) * x / sqrt(x * x + eps * eps))


def smin(x, eps):
    """Smooth min(x, 0) (spec section 3)."""
    return 0.5 * (x - sqrt(x * x + eps * eps))


# ---- Models ---------------------------------------------------------------
# Each model: states (name, lower, upper, scale) without t, controls
# likewise, path constraints (name, lower, upper), and
# rates(x, u, kappa, eps) -> (t', [x'], [c], l), all element-wise over the
# nodes (x, u: dicts of 1 x N rows; kappa: a 1 x N constant row).


class PointMass:
    name = "pm"
    mu = min(MU_F, MU_R)
    p_max = ETA_G * ETA_R * ETA_I * ETA_M * ETA_T * P_E_MAX
    states = [
        ("u_mps", U_MIN, U_MAX, 50.0),
        ("n_m", -INF, INF, 5.0),
        ("alpha_rad", -ALPHA_MAX, ALPHA_MAX, 0.2),
    ]
    controls = [
        ("F_x_N", -2 * mu * M * G, 2 * mu * M * G, M * G),
        ("a_y_mps2", -2 * mu * G, 2 * mu * G, 10.0),
    ]
    paths = [("ellipse", -INF, 1.0), ("wheel power", -INF, 1.0)]

    def rates(self, x, u, kappa, eps):
        sp, n, al = x["u_mps"], x["n_m"], x["alpha_rad"]
        fx, ay = u["F_x_N"], u["a_y_mps2"]
        tp = (1 - n * kappa) / (sp * ca.cos(al))
        gl = self.mu * G
        ellipse = (fx / (gl * M)) ** 2 + (ay / gl) ** 2
        dx = [
            (fx - CD * sp * sp) / M * tp,
            sp * ca.sin(al) * tp,
            ay / sp * tp - kappa,
        ]
        return tp, dx, [ellipse, fx * sp / self.p_max], 0 * tp


class SingleTrack:
    """Spec sections 4-7 with the d-q PMS motor (or the constant-efficiency
    motor, `motor="ce"`), battery on or off."""

    def __init__(self, motor="dq", battery=True):
        self.motor, self.battery = motor, battery
        self.name = f"st-{motor}"
        s = [("Q_b_C", Q_LO, Q_HI, 1e4)] if battery else []
        s += [
            ("u_mps", U_MIN, U_MAX, 50.0),
            ("v_mps", -V_MAX, V_MAX, 1.0),
            ("omega_radps", -OM_MAX, OM_MAX, 1.0),
            ("n_m", -INF, INF, 5.0),
            ("alpha_rad", -ALPHA_MAX, ALPHA_MAX, 0.2),
            ("P_g_W", 0.0, ETA_G * P_E_MAX, 1e5),
        ]
        s += [("P_b_W", -PB_MAX, PB_MAX, 2e4)] if battery else []
        s += [("P_h_W", -INF, 0.0, 1e5), ("delta_rad", -DELTA_MAX, DELTA_MAX, 0.05)]
        self.states = s
        c = [("omega_delta_radps", -WD_MAX, WD_MAX, 0.5), ("j_g_mps3", -J_MAX, J_MAX, 10.0)]
        c += [("j_b_mps3", -J_MAX, J_MAX, 10.0)] if battery else []
        c += [("j_h_mps3", -J_MAX, J_MAX, 10.0)]
        self.controls = c
        p = [("front adherence", -INF, 0.0), ("rear adherence", -INF, 0.0)]
        p += [("battery current", -I_CHG / I_DIS, 1.0)] if battery else []
        p += [("motor current", -1.0, 1.0), ("motor voltage", -INF, 1.0)] if motor == "dq" else []
        self.paths = p

    def rates(self, x, u, kappa, eps):
        sp, v, om, n, al = (x[k] for k in ("u_mps", "v_mps", "omega_radps", "n_m", "alpha_rad"))
        pg, ph, de = x["P_g_W"], x["P_h_W"], x["delta_rad"]
        pb = x["P_b_W"] if self.battery else 0
        wd, jg, jh = u["omega_delta_radps"], u["j_g_mps3"], u["j_h_mps3"]
        jb = u["j_b_mps3"] if self.battery else 0
        # kinematics (section 6)
        tp = (1 - n * kappa) / (sp * ca.cos(al) - v * ca.sin(al))
        n_dot = sp * ca.sin(al) + v * ca.cos(al)
        # powertrain (section 4)
        p_i = flow(ETA_R * pg + pb, ETA_I, eps)
        w = TAU * sp
        cons = []
        if self.motor == "dq":
            c = (2.0 / 3.0) * R_S / (POLES * FLUX) ** 2
            t_em = 2 * p_i / (w + ca.sqrt(w * w + 4 * c * p_i))
            i_q = t_em / (1.5 * POLES * FLUX)
            p_m = w * (t_em - (D_0 + D_1 * w + D_2 * w * w))
            v_d = -POLES * w * L_Q * i_q
            v_q = R_S * i_q + POLES * w * FLUX
            cons_motor = [i_q / IQ_MAX, (v_d * v_d + v_q * v_q) / (V_DC * V_DC / 3)]
        else:
            p_m = flow(p_i, ETA_M, eps)
            cons_motor = []
        p_w = flow(p_m, ETA_T, eps) + ph
        # chassis (section 5)
        s_f = R_B * smin(p_w, eps) / sp
        s_r = p_w / sp - s_f
        s_h = H_CG * (s_f + s_r) / L_AXLES
        n_r = A * M * G / L_AXLES + s_h
        n_f = B * M * G / L_AXLES - s_h
        f_f = K_F * (de - (v + A * om) / sp) * n_f
        f_r = K_R * ((B * om - v) / sp) * n_r
        sd, cd = ca.sin(de), ca.cos(de)
        fy_front = f_f * cd + s_f * sd
        du = (s_r + s_f * cd - f_f * sd - CD * sp * sp) / M + om * v
        dv = (f_r + fy_front) / M - om * sp
        dom = (A * fy_front - B * f_r) / IZ
        cons += [
            (f_f * f_f + s_f * s_f) / (MU_F * N_F0) ** 2 - (n_f / N_F0) ** 2,
            (f_r * f_r + s_r * s_r) / (MU_R * N_R0) ** 2 - (n_r / N_R0) ** 2,
        ]
        dx = {}
        if self.battery:
            q = x["Q_b_C"]
            e_b = E_0 + K_B * (1 - Q_MAX / q) + A_B * ca.exp(B_B * (q - Q_MAX))
            p_bl = flow(pb, 1 / ETA_DC, eps)
            i_b = 2 * p_bl / (e_b + ca.sqrt(e_b * e_b - 4 * R_BAT * p_bl))
            dx["Q_b_C"] = -i_b * tp
            cons.append(i_b / I_DIS)
            dx["P_b_W"] = M * sp * jb * tp
        cons += cons_motor
        dx.update(
            {
                "u_mps": du * tp,
                "v_mps": dv * tp,
                "omega_radps": dom * tp,
                "n_m": n_dot * tp,
                "alpha_rad": om * tp - kappa,
                "P_g_W": M * sp * jg * tp,
                "P_h_W": M * sp * jh * tp,
                "delta_rad": wd * tp,
            }
        )
        reg = REG * (wd * wd + (jg * jg + jb * jb + jh * jh) / 100.0) * tp
        return tp, [dx[name] for name, *_ in self.states], cons, reg


# ---- Track and mesh -------------------------------------------------------


def read_profile(path):
    """A curvature profile CSV (spec section 1, format 2)."""
    length, rows = None, []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("#"):
                key, _, value = line[1:].partition("=")
                if key.strip() == "length_m":
                    length = float(value)
                continue
            if not line or line.startswith("s_m"):
                continue
            rows.append([float(v) for v in line.split(",")])
    if length is None:
        sys.exit(f"{path}: no '# length_m = ...' line")
    return length, np.array(rows)


def mesh_nodes(length, profile, ds):
    """apex's uniform mesh: N = round(L / ds), s_k = k L / N, track data
    linear between the profile's rows and periodic."""
    n = max(1, int(round(length / ds)))
    s = np.array([k * length / n for k in range(n)])
    sp = np.append(profile[:, 0], length)
    road = [np.interp(s, sp, np.append(profile[:, c], profile[0, c])) for c in (1, 2, 3)]
    return s, length / n, road[0], road[1], road[2]


# ---- Quasi-steady-state lap of the point mass (the first guess) -----------


def qss_lap(kappa, ds):
    """Forward/backward apex-speed method on the reference line (n = 0,
    alpha = 0) in w = u^2, Heun steps, both passes periodic."""
    pm = PointMass()
    gl, n = pm.mu * G, len(kappa)
    top = (pm.p_max / CD) ** (1 / 3)
    limit = np.minimum(((CD / (gl * M)) ** 2 + (kappa / gl) ** 2) ** -0.25, top) ** 2

    def grip(w, k):
        r = w * k / gl
        return M * gl * math.sqrt(max(0.0, 1 - r * r))

    def acc(w, k):
        w = max(w, 1e-12)
        return 2 * (min(grip(w, k), pm.p_max / math.sqrt(w)) - CD * w) / M

    def brk(w, k):
        return 2 * (grip(w, k) + CD * w) / M

    def heun(w, f, ki, kj):
        f0 = f(w, ki)
        w1 = max(w + ds * f0, 0.0)
        return max(w + 0.5 * ds * (f0 + f(w1, kj)), 0.0)

    start = int(np.argmin(limit))

    def periodic_pass(lim, forward, f):
        step = 1 if forward else -1
        w0, w = lim[start], np.zeros(n)
        for _ in range(100):
            w[start] = w0
            i = start
            for _ in range(n - 1):
                j = (i + step) % n
                w[j] = min(heun(w[i], f, kappa[i], kappa[j]), lim[j])
                i = j
            back = min(heun(w[i], f, kappa[i], kappa[start]), lim[start])
            if back >= w0 * (1 - 1e-12):
                return w
            w0 = back
        sys.exit("qss: the periodic speed profile did not settle")

    w = periodic_pass(periodic_pass(limit, True, acc), False, brk)
    speed = np.sqrt(w)
    ax = np.empty(n)
    for i in range(n):
        central = (w[(i + 1) % n] - w[(i - 1) % n]) / (4 * ds)
        g_i, drag = grip(w[i], kappa[i]), CD * w[i]
        ax[i] = min(max(central, (-g_i - drag) / M), (min(g_i, pm.p_max / speed[i]) - drag) / M)
    lap = float(np.sum(0.5 * ds * (1 / speed + 1 / np.roll(speed, -1))))
    return {"u": speed, "ax": ax, "ay": w * kappa, "lap": lap}


def pm_guess(q):
    """Point-mass variables from the QSS lap (on the line: n = alpha = 0)."""
    return {
        "u_mps": q["u"],
        "n_m": 0 * q["u"],
        "alpha_rad": 0 * q["u"],
        "F_x_N": M * q["ax"] + CD * q["u"] ** 2,
        "a_y_mps2": q["ay"],
    }


def st_guess(model, pm, eps):
    """Single-track variables from a point-mass lap: the quasi-steady trim
    (dOmega/dt = 0, constant sideslip) for v, Omega and delta, the wheel
    power through the powertrain for P_g (clipped) or the brakes, P_b = 0,
    Q_b = Q_0, controls 0; u, n and alpha, which both models have, are
    the point mass's (as apex's warm start copies variables by name)."""
    sp = np.maximum(pm["u_mps"], U_MIN)
    fx, ay_n = pm["F_x_N"], pm["a_y_mps2"]
    a_t = (fx - CD * sp**2) / M
    om = np.clip(ay_n / sp, -OM_MAX, OM_MAX)
    n_pts = len(sp)
    v, de, pw = np.zeros(n_pts), np.zeros(n_pts), (M * a_t + CD * sp**2) * sp
    u = sp.copy()
    for _ in range(30):
        u = np.sqrt(np.maximum(sp**2 - v**2, U_MIN**2))
        beta = np.arctan2(v, u)
        ax = a_t * np.cos(beta) - ay_n * np.sin(beta)
        ay = a_t * np.sin(beta) + ay_n * np.cos(beta)
        s_f = R_B * 0.5 * (pw - np.sqrt(pw**2 + eps**2)) / u
        s_h = pw / u * H_CG / L_AXLES
        n_r = np.maximum(s_h + A * M * G / L_AXLES, 0.05 * N_R0)
        n_f = np.maximum(-s_h + B * M * G / L_AXLES, 0.05 * N_F0)
        f_r = A * M * ay / L_AXLES
        fy_f = B * M * ay / L_AXLES
        v = np.clip(om * B - u * f_r / (K_R * n_r), -V_MAX, V_MAX)
        f_f = (fy_f - s_f * np.sin(de)) / np.cos(de)
        de = np.clip(f_f / (K_F * n_f) + (v + A * om) / u, -DELTA_MAX, DELTA_MAX)
        pw = u * (M * ax + CD * u**2 + f_f * np.sin(de) + s_f * (1 - np.cos(de)))

    def p_t(p_g):
        p_i = flow(ETA_R * p_g, ETA_I, eps)
        if model.motor == "dq":
            w = TAU * u
            c = (2.0 / 3.0) * R_S / (POLES * FLUX) ** 2
            t_em = 2 * p_i / (w + sqrt(w * w + 4 * c * p_i))
            p_m = w * (t_em - (D_0 + D_1 * w + D_2 * w * w))
        else:
            p_m = flow(p_i, ETA_M, eps)
        return flow(p_m, ETA_T, eps)

    pg_max = ETA_G * P_E_MAX
    lo, hi = np.zeros(n_pts), np.full(n_pts, pg_max)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = p_t(mid) < pw
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    p_g = 0.5 * (lo + hi)
    pt0, ptmax = p_t(np.zeros(n_pts)), p_t(np.full(n_pts, pg_max))
    p_h = np.where(pw <= pt0, np.minimum(pw - pt0, 0.0), 0.0)
    p_g = np.where(pw <= pt0, 0.0, np.where(pw >= ptmax, pg_max, p_g))
    z = {name: np.zeros(n_pts) for name, *_ in model.states + model.controls}
    z.update(
        v_mps=v, omega_radps=om, P_g_W=p_g, P_h_W=p_h, delta_rad=de,
    )
    z.update({k: pm[k] for k in ("u_mps", "n_m", "alpha_rad")})
    if model.battery:
        z["Q_b_C"] = np.full(n_pts, Q_0)
    return z


# ---- The trapezoidal NLP --------------------------------------------------


class Trapezoid:
    """The NLP of `model` on the mesh, in apex's variable and row order:
    per node [states, controls]; per interval [defects, path constraints of
    its first node]. Parameter p = eps (the smoothing width)."""

    def __init__(self, model, h, kappa, w_left, w_right, build="map"):
        self.model, self.n = model, len(kappa)
        n, nx, nu = self.n, len(model.states), len(model.controls)
        self.names = [v[0] for v in model.states + model.controls]
        self.nv = nx + nu
        scale = np.array([v[3] for v in model.states + model.controls])
        if build == "sx":
            # the whole NLP as one SX graph, the model element-wise on rows
            X = ca.SX.sym("x", self.nv, n)
            eps = ca.SX.sym("eps")
            z = {name: scale[i] * X[i, :] for i, name in enumerate(self.names)}
            tp, dx, cons, reg = model.rates(
                {k: z[k] for k, *_ in model.states},
                {k: z[k] for k, *_ in model.controls},
                ca.DM(kappa).T,
                eps,
            )
        else:
            # one SX function per point, mapped over the nodes in an MX graph
            zp, kp, ep = ca.SX.sym("z", self.nv), ca.SX.sym("kappa"), ca.SX.sym("eps")
            z = {name: scale[i] * zp[i] for i, name in enumerate(self.names)}
            out = model.rates(
                {k: z[k] for k, *_ in model.states}, {k: z[k] for k, *_ in model.controls}, kp, ep
            )
            point = ca.Function("point", [zp, kp, ep], [ca.vertcat(out[0], *out[1], *out[2], out[3])])
            X = ca.MX.sym("x", self.nv, n)
            eps = ca.MX.sym("eps")
            Y = point.map(n)(X, ca.DM(kappa).T, eps)
            nx_, nc_ = len(model.states), len(out[2])
            tp = Y[0, :]
            dx = [Y[1 + i, :] for i in range(nx_)]
            cons = [Y[1 + nx_ + j, :] for j in range(nc_)]
            reg = Y[1 + nx_ + nc_, :]
        roll = lambda e: ca.horzcat(e[:, 1:], e[:, :1])  # noqa: E731 (node k+1)
        rows = []
        for i, (_, _, _, sc) in enumerate(model.states):
            rows.append(roll(X[i, :]) - X[i, :] - 0.5 * h * (dx[i] + roll(dx[i])) / sc)
        rows += cons
        self.nc = len(cons)
        g = ca.vec(ca.vertcat(*rows))  # per interval: defects, then paths
        f = ca.sum2(h * (tp + reg))  # uniform mesh: every node weighs h
        self.nlp = {"x": ca.vec(X), "p": eps, "f": f, "g": g}
        self.f_parts = ca.Function("parts", [ca.vec(X), eps], [ca.sum2(h * tp), ca.sum2(h * reg)])
        lo = np.array([v[1] for v in model.states + model.controls]) / scale
        hi = np.array([v[2] for v in model.states + model.controls]) / scale
        lbx, ubx = np.tile(lo, (n, 1)), np.tile(hi, (n, 1))
        i_n = self.names.index("n_m")
        lbx[:, i_n] = -(w_right - 0.5 * W_CAR) / 5.0
        ubx[:, i_n] = (w_left - 0.5 * W_CAR) / 5.0
        if "Q_b_C" in self.names:
            i_q = self.names.index("Q_b_C")
            lbx[0, i_q] = ubx[0, i_q] = Q_0 / 1e4
        self.lbx, self.ubx = lbx.ravel(), ubx.ravel()
        glo = [0.0] * nx + [c[1] for c in model.paths]
        ghi = [0.0] * nx + [c[2] for c in model.paths]
        self.lbg, self.ubg = np.tile(glo, n), np.tile(ghi, n)
        self.row_names = [v[0] for v in model.states] + [c[0] for c in model.paths]
        self.scale = scale

    def solver(self, options):
        return ca.nlpsol(self.model.name.replace("-", "_"), "ipopt", self.nlp, options)

    def pack(self, z):
        """Scaled variables from unscaled per-node values {name: array}."""
        x = np.stack([np.asarray(z[k], dtype=float) for k in self.names], axis=1)
        x = np.clip(x / self.scale, self.lbx.reshape(self.n, -1), self.ubx.reshape(self.n, -1))
        return x.ravel()

    def unpack(self, x):
        x = np.asarray(x).reshape(self.n, self.nv) * self.scale
        return {k: x[:, i] for i, k in enumerate(self.names)}

    def carry(self, other, sol):
        """Multipliers for this NLP from `other`'s solution: the rows and
        bounds whose state, constraint or variable name both have, 0 else."""
        lam_x = np.zeros((self.n, self.nv))
        ox = np.asarray(sol["lam_x"]).reshape(other.n, other.nv)
        for i, k in enumerate(self.names):
            if k in other.names:
                lam_x[:, i] = ox[:, other.names.index(k)]
        nr = len(self.row_names)
        lam_g = np.zeros((self.n, nr))
        og = np.asarray(sol["lam_g"]).reshape(other.n, len(other.row_names))
        for i, k in enumerate(self.row_names):
            if k in other.row_names:
                lam_g[:, i] = og[:, other.row_names.index(k)]
        return lam_x.ravel(), lam_g.ravel()


def ipopt_options(tol, mu_init=None, warm=False, print_level=0):
    o = {"tol": tol, "linear_solver": "mumps", "print_level": print_level, "sb": "yes"}
    if mu_init is not None:
        o["mu_init"] = mu_init
    if warm:
        o["warm_start_init_point"] = "yes"
    return {"ipopt": o, "print_time": False}


def solve_lap(profile_path, ds, battery, build="map", print_level=0, verbose=True):
    """One homotopy, NLP construction included; returns the results."""
    clock, cpu = time.perf_counter(), time.process_time()
    length, profile = read_profile(profile_path)
    s, h, kappa, w_left, w_right = mesh_nodes(length, profile, ds)
    stages = []

    def stage(name, nlp, solver, x0, p, lam=None, t0=None):
        args = {"x0": x0, "p": p, "lbx": nlp.lbx, "ubx": nlp.ubx, "lbg": nlp.lbg, "ubg": nlp.ubg}
        if lam is not None:
            args["lam_x0"], args["lam_g0"] = lam
        t_solve = time.perf_counter()
        sol = solver(**args)
        t_solve = time.perf_counter() - t_solve
        st = solver.stats()
        lap, reg = (float(v) for v in nlp.f_parts(sol["x"], p))
        stages.append(
            {
                "name": name,
                "status": st["return_status"],
                "success": bool(st["success"]),
                "iterations": int(st["iter_count"]),
                "time_s": time.perf_counter() - t0,
                "ipopt_s": t_solve,
                "callbacks_s": sum(v for k, v in st.items() if k.startswith("t_wall_nlp_")),
                "lap_time_s": lap,
                "objective": float(sol["f"]),
            }
        )
        if verbose:
            r = stages[-1]
            print(
                f"  {name:<10} {r['status']:<20} {r['iterations']:>5} {r['time_s']:>9.3f} "
                f"{r['ipopt_s']:>9.3f} {lap:>14.6f}",
                flush=True,
            )
        if not st["success"]:
            sys.exit(f"stage {name}: {st['return_status']}")
        return sol

    if verbose:
        print(f"casadi {ca.__version__}: st-dq on {profile_path} (battery "
              f"{'on' if battery else 'off'}), trapezoidal, ds = {ds} m, {len(s)} nodes")
        print(f"  {'stage':<10} {'status':<20} {'iter':>5} {'time [s]':>9} {'ipopt [s]':>9} "
              f"{'lap [s]':>14}")
    q = qss_lap(kappa, h)

    t0 = time.perf_counter()
    pm = Trapezoid(PointMass(), h, kappa, w_left, w_right, build)
    pm_sol = stage("pm", pm, pm.solver(ipopt_options(1e-3, print_level=print_level)),
                   pm.pack(pm_guess(q)), 0.0, t0=t0)

    t0 = time.perf_counter()
    st = Trapezoid(SingleTrack("dq", battery), h, kappa, w_left, w_right, build)
    x0 = st.pack(st_guess(st.model, pm.unpack(pm_sol["x"]), WIDE_EPS))
    wide = st.solver(ipopt_options(1e-8, mu_init=1e-3, warm=True, print_level=print_level))
    wide_sol = stage("st-dq-wide", st, wide, x0, WIDE_EPS, st.carry(pm, pm_sol), t0=t0)

    t0 = time.perf_counter()
    sharp = st.solver(ipopt_options(1e-8, mu_init=1e-9, warm=True, print_level=print_level))
    lam = (np.asarray(wide_sol["lam_x"]).ravel(), np.asarray(wide_sol["lam_g"]).ravel())
    sol = stage("st-dq", st, sharp, np.asarray(wide_sol["x"]).ravel(), EPS, lam, t0=t0)
    g = np.asarray(ca.Function("g", [st.nlp["x"], st.nlp["p"]], [st.nlp["g"]])(sol["x"], EPS))
    viol = float(np.max(np.maximum(st.lbg - g.ravel(), g.ravel() - st.ubg)))
    last = stages[-1]
    return {
        "casadi": ca.__version__,
        "build": build,
        "nodes": len(s),
        "lap_time_s": last["lap_time_s"],
        "objective": last["objective"],
        "iterations": sum(r["iterations"] for r in stages),
        "wall_s": time.perf_counter() - clock,
        "cpu_s": time.process_time() - cpu,
        "ipopt_s": sum(r["ipopt_s"] for r in stages),
        "max_constraint_violation": viol,
        "qss_lap_s": q["lap"],
        "stages": stages,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--profile", required=True, help="curvature profile CSV (apex track export)")
    ap.add_argument("--ds", type=float, default=5.0)
    ap.add_argument("--battery", choices=["on", "off"], default="on")
    ap.add_argument("--repeat", type=int, default=1, help="solves (the median wall time is kept)")
    ap.add_argument(
        "--build",
        choices=["sx", "map"],
        default="map",
        help="map (default): a per-point SX function mapped over the nodes in MX; sx: one SX graph",
    )
    ap.add_argument("--print-level", type=int, default=0, help="IPOPT's print_level")
    ap.add_argument("--json", help="write the results here")
    a = ap.parse_args()
    runs = [
        solve_lap(a.profile, a.ds, a.battery == "on", a.build, a.print_level, verbose=(i == 0))
        for i in range(a.repeat)
    ]
    out = runs[0]
    out["wall_s_runs"] = [r["wall_s"] for r in runs]
    out["wall_s_median"] = statistics.median(out["wall_s_runs"])
    out["ipopt_s_median"] = statistics.median(r["ipopt_s"] for r in runs)
    print(f"lap time {out['lap_time_s']:.6f} s (J = {out['objective']:.6f} s), "
          f"{out['iterations']} iterations, max constraint violation "
          f"{out['max_constraint_violation']:.2e}; wall {out['wall_s_median']:.3f} s "
          f"(median of {a.repeat}), IPOPT {out['ipopt_s_median']:.3f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
