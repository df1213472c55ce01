#!/usr/bin/env python3
"""Peer solvers on rhcd's direct unicycle OCP: IPOPT and fatrop (CasADi,
multiple shooting, exact Hessian, tol 1e-8), each from several initial
guesses; writes the best cost and u*_0 of every case as JSON.

The OCP is written here from its definition, not from rhcd's code:
  state s = (x, y, theta, v, omega), input u = (F, tau), one RK4 step of the
  grid step per step with u held; output point y(s) = (x + la cos th,
  v cos th - la omega sin th, y + la sin th, v sin th + la omega cos th);
  J = sum_i dt (y_i' Q y_i + u_i' R u_i) + y_N' P y_N, with P from Chen and
  Allgower's Lyapunov equation on the output point's double integrator
  (the LQR gain from the CARE with the same Q and R), margin kappa.

    python scripts/peer_nmpc.py OUT.json [--times]    (scripts/peer_nmpc.sh makes the venv)

Every solve is timed (wall clock around the solve, after one untimed solve
that absorbs CasADi's set-up); --times adds a warm solve: the best optimum
shifted by one sampling period, from a perturbed state one period on.
"""

import json
import math
import sys
import time

import casadi as ca
import numpy as np

M, J, LA = 4.0, 0.08, 0.25
Q = np.eye(4)
R = np.diag([0.0625, 9.765625])
KAPPA = 0.1
HORIZON = 5.0
BOUNDS = ([-4.0, -1.0], [4.0, 1.0])

# (name, output-point x0 [px, vx, py, vy], theta0, N, bounded)
CASES = [
    ("paper-N100", [6.0, 2.0, 5.0, -4.0], math.atan2(-4.0, 2.0), 100, False),
    ("paper-N500", [6.0, 2.0, 5.0, -4.0], math.atan2(-4.0, 2.0), 500, False),
    ("paper-N100-bounded", [6.0, 2.0, 5.0, -4.0], math.atan2(-4.0, 2.0), 100, True),
    ("paper-N500-bounded", [6.0, 2.0, 5.0, -4.0], math.atan2(-4.0, 2.0), 500, True),
    ("left-N100", [-3.0, 0.0, 4.0, 1.0], 2.0, 100, False),
    ("left-N100-bounded", [-3.0, 0.0, 4.0, 1.0], 2.0, 100, True),
    ("away-N200-bounded", [2.0, -1.0, -3.0, 0.0], -2.5, 200, True),
    ("rest-N250", [1.5, 0.0, 1.0, 0.0], 0.0, 250, False),
]


def care(a, b, q, r):
    """The stabilizing CARE solution, from the stable invariant subspace of
    the Hamiltonian matrix."""
    n = a.shape[0]
    h = np.block([[a, -b @ np.linalg.solve(r, b.T)], [-q, -a.T]])
    w, v = np.linalg.eig(h)
    stable = v[:, w.real < 0]
    x1, x2 = stable[:n], stable[n:]
    p = np.real(x2 @ np.linalg.inv(x1))
    return (p + p.T) / 2


def terminal_weight():
    a = np.zeros((4, 4))
    a[0, 1] = a[2, 3] = 1.0
    b = np.zeros((4, 2))
    b[1, 0] = b[3, 1] = 1.0
    p = care(a, b, Q, R)
    k = np.linalg.solve(R, b.T @ p)
    ak = a - b @ k + KAPPA * np.eye(4)
    # (A_K + kI)' P + P (A_K + kI) = -(Q + K' R K), by Kronecker products.
    lhs = np.kron(np.eye(4), ak.T) + np.kron(ak.T, np.eye(4))
    rhs = -(Q + k.T @ R @ k).reshape(-1, order="F")
    pk = np.linalg.solve(lhs, rhs).reshape(4, 4, order="F")
    return (pk + pk.T) / 2


P = terminal_weight()


def f(s, u):
    return ca.vertcat(s[3] * ca.cos(s[2]), s[3] * ca.sin(s[2]), s[4], u[0] / M, u[1] / J)


def rk4(s, u, dt):
    k1 = f(s, u)
    k2 = f(s + dt / 2 * k1, u)
    k3 = f(s + dt / 2 * k2, u)
    k4 = f(s + dt * k3, u)
    return s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def output(s):
    c, sn = ca.cos(s[2]), ca.sin(s[2])
    return ca.vertcat(s[0] + LA * c, s[3] * c - LA * s[4] * sn, s[1] + LA * sn, s[3] * sn + LA * s[4] * c)


def from_output(p, th):
    c, s = math.cos(th), math.sin(th)
    v = p[1] * c + p[3] * s
    omega = (-p[1] * s + p[3] * c) / LA
    return [p[0] - LA * c, p[2] - LA * s, th, v, omega]


def build(n, bounded, solver):
    """The NLP in multiple-shooting form, variables interleaved stage by stage
    (x0, u0, x1, u1, ..., xN) and each stage's constraints in order (its
    dynamics, then its input bounds), which is what fatrop's structure
    detection reads; expanded to SX for both solvers."""
    dt = HORIZON / n
    opti = ca.Opti()
    xs, us = [], []
    for i in range(n):
        xs.append(opti.variable(5))
        us.append(opti.variable(2))
    xs.append(opti.variable(5))
    x0 = opti.parameter(5)
    cost = 0
    opti.subject_to(xs[0] == x0)
    for i in range(n):
        opti.subject_to(xs[i + 1] == rk4(xs[i], us[i], dt))
        if bounded:
            opti.subject_to(opti.bounded(BOUNDS[0][0], us[i][0], BOUNDS[1][0]))
            opti.subject_to(opti.bounded(BOUNDS[0][1], us[i][1], BOUNDS[1][1]))
        y = output(xs[i])
        cost += dt * (ca.mtimes([y.T, Q, y]) + ca.mtimes([us[i].T, R, us[i]]))
    y = output(xs[n])
    opti.minimize(cost + ca.mtimes([y.T, P, y]))
    common = {"expand": True, "print_time": False}
    if solver == "ipopt":
        opti.solver("ipopt", common, {"print_level": 0, "tol": 1e-8, "max_iter": 3000})
    else:
        opti.solver("fatrop", {**common, "structure_detection": "auto", "debug": False,
                               "fatrop": {"print_level": 0, "tol": 1e-8, "max_iter": 3000}})
    return opti, ca.horzcat(*xs), ca.horzcat(*us), x0


def guesses(s0, n, rng):
    """Initial guesses: at rest at x0; zero; a straight line to the origin;
    two random input sequences."""
    hold = np.tile(np.array(s0)[:, None], (1, n + 1))
    line = np.array([np.linspace(v, 0.0, n + 1) for v in s0])
    out = [("hold", hold, np.zeros((2, n))), ("zero", np.zeros((5, n + 1)), np.zeros((2, n))),
           ("line", line, np.zeros((2, n)))]
    for k in range(2):
        out.append((f"random{k}", hold, rng.normal(0, [[2.0], [0.5]], (2, n))))
    return out


def solve(opti, x, u, x0, s0, gx, gu):
    """(cost, u, x, iterations, wall ms of the solve) or None on failure."""
    opti.set_value(x0, s0)
    opti.set_initial(x, gx)
    opti.set_initial(u, gu)
    t = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        return None
    wall = 1e3 * (time.perf_counter() - t)
    return (*solved(opti, sol, x, u), wall)


def solved(opti, sol, x, u):
    return (float(sol.value(opti.f)), np.array(sol.value(u)), np.array(sol.value(x)),
            opti.stats().get("iter_count", -1))


def main():
    out_path = sys.argv[1]
    with_times = "--times" in sys.argv
    rng = np.random.default_rng(3)
    results = []
    for name, p0, th0, n, bounded in CASES:
        s0 = from_output(p0, th0)
        case = {"name": name, "initial_output": p0, "theta0": th0, "steps": n, "bounded": bounded,
                "solvers": {}}
        best = None
        for solver in ("ipopt", "fatrop"):
            opti, x, u, x0 = build(n, bounded, solver)
            # One solve first, so that the times below exclude CasADi's
            # one-off set-up (expansion to SX, code generation).
            solve(opti, x, u, x0, s0, *guesses(s0, n, rng)[0][1:])
            runs = []
            for gname, gx, gu in guesses(s0, n, rng):
                r = solve(opti, x, u, x0, s0, gx, gu)
                if r is None:
                    runs.append({"guess": gname, "failed": True})
                    continue
                cost, us, xs, iters, wall = r
                runs.append({"guess": gname, "cost": cost, "iterations": iters, "solve_ms": wall})
                if best is None or cost < best[0]:
                    best = (cost, us[:, 0].tolist(), solver, gname, xs, us)
            case["solvers"][solver] = runs
            if with_times and best is not None:
                # Warm: one sampling period (0.5 s) on, from the optimum's state
                # there perturbed, the optimum shifted (its tail held).
                shift = round(0.5 / (HORIZON / n))
                xs, us = best[4], best[5]
                # The same step as rhcd's bench (benches/controller.rs, nmpc_warm).
                s1 = (xs[:, shift] + np.array([0.1, -0.1, 0.05, 0.1, -0.1])).tolist()
                gx = np.hstack([xs[:, shift:], np.tile(xs[:, -1:], (1, shift))])
                gu = np.hstack([us[:, shift:], np.tile(us[:, -1:], (1, shift))])
                r = solve(opti, x, u, x0, s1, gx, gu)
                if r is not None:
                    case["solvers"][solver + "_warm_ms"] = r[4]
        case["best_cost"], case["best_u0"], case["best_solver"], case["best_guess"] = best[:4]
        results.append(case)
        print(f"{name}: best {best[0]:.6f} by {best[2]} from {best[3]}, u0 {best[1]}", file=sys.stderr)
    with open(out_path, "w") as f:
        json.dump({"casadi": ca.__version__, "tolerance": 1e-8, "cases": results}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
