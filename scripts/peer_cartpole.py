#!/usr/bin/env python3
"""Peer solvers on acados' pendulum-on-cart swing-up: the open-loop optimum
by acados (SQP) and IPOPT (CasADi), and closed loops with acados' converged
SQP and real-time iteration (SQP_RTI), with and without a coasting first
interval, on the model's plant and on a heavier cart.

The problem, written here from its definition:
  x = (p, theta, v, omega), theta = 0 upright, u = F with |F| <= 80;
  N = 40 intervals of 0.02 s, each one classical RK4 step with F held;
  J = sum_i 0.02 (x_i' Q x_i + u_i' R u_i) + x_N' P x_N, P = Q.
The plant integrates the continuous dynamics by RK4 at 1 ms, F held over
each 0.02 s sampling period; the closed-loop cost C sums the same stage
cost at the samples for 100 periods, plus x_100' Q x_100.

    python scripts/peer_cartpole.py OUT.json [CSV]    (scripts/peer_cartpole.sh makes the venv)

CSV (default: OUT.json's folder, peer_cartpole_open_loop.csv) gets the best
open-loop optimum: i, p, theta, v, omega, F (F empty at i = N).
"""

import contextlib
import ctypes
import io
import json
import os
import platform
import sys
import time
from datetime import datetime, timezone
from importlib.metadata import version
from pathlib import Path

import casadi as ca
import numpy as np

import acados
from acados.acados_template import AcadosModel, AcadosOcp, AcadosOcpSolver

CART_MASS, POLE_MASS, LENGTH, GRAVITY = 1.0, 0.1, 0.8, 9.81
HEAVY_CART_MASS = 1.1
PLANTS = {"perfect": CART_MASS, "heavy_cart": HEAVY_CART_MASS}  # true cart masses; the model's is 1
N, DT = 40, 0.02
F_MAX = 80.0
Q = np.diag([1e3, 1e3, 1e-2, 1e-2])
R = np.array([[1e-2]])
P = Q
X0 = np.array([0.0, np.pi, 0.0, 0.0])
STEPS, H, PLANT_DT = 100, 0.02, 0.001
TOL, QP_TOL, IPOPT_TOL = 1e-8, 1e-10, 1e-10
SQP_MAX_ITER = 200
RTI_INITIAL_ITERATIONS = 5  # as acados' closed-loop example
HELD_WINDOW, HELD_THETA = 0.5, 0.1  # s, rad: swung up if |theta| stays below over the last window

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "target" / "peer-cartpole-acados"


def ode(x, u, cart_mass):
    """The continuous dynamics, for CasADi symbols and numpy arrays alike."""
    lib = ca if isinstance(x, (ca.SX, ca.MX)) else np
    theta, v, omega = x[1], x[2], x[3]
    f = u[0]
    s, c = lib.sin(theta), lib.cos(theta)
    m, l, g = POLE_MASS, LENGTH, GRAVITY
    den = cart_mass + m - m * c * c
    dv = (-m * l * s * omega**2 + m * g * c * s + f) / den
    domega = (-m * l * c * s * omega**2 + f * c + (cart_mass + m) * g * s) / (l * den)
    if lib is ca:
        return ca.vertcat(v, omega, dv, domega)
    return np.array([v, omega, dv, domega])


def rk4(x, u, dt, cart_mass):
    k1 = ode(x, u, cart_mass)
    k2 = ode(x + dt / 2 * k1, u, cart_mass)
    k3 = ode(x + dt / 2 * k2, u, cart_mass)
    k4 = ode(x + dt * k3, u, cart_mass)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def plant(x, u, cart_mass):
    """One sampling period of the true plant: 20 RK4 steps of 1 ms, F held."""
    for _ in range(round(H / PLANT_DT)):
        x = rk4(x, u, PLANT_DT, cart_mass)
    return x


def ocp_cost(xs, us):
    stage = sum(DT * (x @ Q @ x + u @ R @ u) for x, u in zip(xs[:-1], us))
    return float(stage + xs[-1] @ P @ xs[-1])


def defect(xs, us):
    """Largest gap between a trajectory and one model RK4 step per interval."""
    return max(float(np.max(np.abs(xs[i + 1] - rk4(xs[i], us[i], DT, CART_MASS)))) for i in range(N))


@contextlib.contextmanager
def quiet():
    """Silences stdout, C's included: IPOPT's banner and acados' notes come
    from C code, past sys.stdout."""
    sys.stdout.flush()
    saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


# --- acados ---------------------------------------------------------------

def load_acados_libraries():
    """Points acados' code generation at the package's own tree, and loads
    its libraries globally in link order: they carry no run path, and so the
    generated solvers find them without LD_LIBRARY_PATH."""
    os.environ.setdefault("ACADOS_SOURCE_DIR", acados.DIR)
    os.environ.setdefault("ACADOS_PYTHON_INTERFACE_PATH", acados.TEMPLATE_DIR)
    os.environ.setdefault("TERA_PATH", acados.TERA_PATH)
    for lib in ("libblasfeo.so", "libhpipm.so", "libqpOASES_e.so.3.1", "libacados.so"):
        ctypes.CDLL(os.path.join(acados.LIB_DIR, lib), mode=ctypes.RTLD_GLOBAL)


def acados_solver(nlp_solver_type):
    name = "cartpole_" + nlp_solver_type.lower()
    model = AcadosModel()
    model.name = name
    model.x = ca.SX.sym("x", 4)
    model.u = ca.SX.sym("u", 1)
    model.xdot = ca.SX.sym("xdot", 4)
    model.f_expl_expr = ode(model.x, model.u, CART_MASS)
    model.f_impl_expr = model.xdot - model.f_expl_expr

    ocp = AcadosOcp()
    ocp.model = model
    ocp.dims.N = N
    # LINEAR_LS is 0.5 ||Vx x + Vu u||_W^2 and this acados scales every stage
    # cost by its time step (0.02) but not the terminal one: W = 2 diag(Q, R)
    # and W_e = 2 P make acados' objective J.
    ocp.cost.cost_type = ocp.cost.cost_type_e = "LINEAR_LS"
    ocp.cost.W = 2 * np.block([[Q, np.zeros((4, 1))], [np.zeros((1, 4)), R]])
    ocp.cost.W_e = 2 * P
    ocp.cost.Vx = np.vstack([np.eye(4), np.zeros((1, 4))])
    ocp.cost.Vu = np.vstack([np.zeros((4, 1)), np.eye(1)])
    ocp.cost.Vx_e = np.eye(4)
    ocp.cost.yref = np.zeros(5)
    ocp.cost.yref_e = np.zeros(4)
    ocp.constraints.lbu = np.array([-F_MAX])
    ocp.constraints.ubu = np.array([F_MAX])
    ocp.constraints.idxbu = np.array([0])
    ocp.constraints.x0 = X0

    opts = ocp.solver_options
    opts.tf = N * DT
    opts.integrator_type = "ERK"  # 4 stages, 1 step: one classical RK4 step per interval
    opts.sim_method_num_stages = 4
    opts.sim_method_num_steps = 1
    opts.hessian_approx = "GAUSS_NEWTON"
    opts.qp_solver = "PARTIAL_CONDENSING_HPIPM"
    opts.qp_solver_cond_N = N
    opts.nlp_solver_type = nlp_solver_type
    if nlp_solver_type == "SQP":
        # Full steps fail to converge on a few heavy-cart samples (the plan
        # far off the measured state); a merit line search converges on all.
        opts.globalization = "MERIT_BACKTRACKING"
        opts.tol = TOL
        opts.qp_tol = QP_TOL
        opts.nlp_solver_max_iter = SQP_MAX_ITER
    ocp.code_export_directory = str(BUILD / name)

    BUILD.mkdir(parents=True, exist_ok=True)
    return AcadosOcpSolver(ocp, json_file=str(BUILD / f"{name}.json"), verbose=False)


def acados_get(solver):
    xs = np.array([solver.get(i, "x") for i in range(N + 1)])
    us = np.array([solver.get(i, "u") for i in range(N)])
    return xs, us


def acados_set(solver, xs, us):
    for i in range(N + 1):
        solver.set(i, "x", xs[i])
    for i in range(N):
        solver.set(i, "u", us[i])


def sqp_iterations(solver):
    return int(np.ravel(solver.get_stats("sqp_iter"))[0])


def timed_solve(solver):
    """Status, wall time around the call, and acados' own time_tot."""
    t = time.perf_counter()
    status = solver.solve()
    wall = time.perf_counter() - t
    return int(status), wall, float(np.ravel(solver.get_stats("time_tot"))[0])


def acados_fix_x0(solver, x0):
    solver.set(0, "lbx", x0)
    solver.set(0, "ubx", x0)


def acados_open_loop(solver, guess_name, guess):
    solver.reset()
    if guess is not None:
        acados_set(solver, *guess)
    acados_fix_x0(solver, X0)
    status, seconds, _ = timed_solve(solver)
    xs, us = acados_get(solver)
    return {
        "guess": guess_name,
        "status": status,
        "sqp_iterations": sqp_iterations(solver),
        "residuals_stat_eq_ineq_comp": [float(r) for r in solver.get_residuals()],
        "cost_acados": float(solver.get_cost()),  # acados' objective ...
        "cost": ocp_cost(xs, us),  # ... and J evaluated here on its trajectory
        "max_rk4_defect": defect(xs, us),
        "solve_ms": seconds * 1e3,
    }, (xs, us)


# --- IPOPT ----------------------------------------------------------------

def ipopt_solver():
    x, u = ca.SX.sym("x", 4), ca.SX.sym("u", 1)
    step = ca.Function("step", [x, u], [rk4(x, u, DT, CART_MASS)])
    X, U = ca.SX.sym("X", 4, N + 1), ca.SX.sym("U", 1, N)
    cost = sum(DT * (ca.bilin(Q, X[:, i]) + ca.bilin(R, U[:, i])) for i in range(N)) + ca.bilin(P, X[:, N])
    gaps = [X[:, 0] - X0] + [X[:, i + 1] - step(X[:, i], U[:, i]) for i in range(N)]
    z = ca.vertcat(ca.vec(X), ca.vec(U))
    solver = ca.nlpsol("ipopt", "ipopt", {"x": z, "f": cost, "g": ca.vertcat(*gaps)},
                       {"ipopt.tol": IPOPT_TOL, "ipopt.print_level": 0, "print_time": False,
                        # IPOPT relaxes bounds by 1e-8 by default: |F| would reach 80 + 8e-7
                        # and J fall below the bounded optimum.
                        "ipopt.bound_relax_factor": 0.0})
    nz_x = 4 * (N + 1)
    lbz = np.concatenate([np.full(nz_x, -np.inf), np.full(N, -F_MAX)])
    ubz = -lbz
    ubz[:nz_x] = np.inf

    def solve(guess_xs, guess_us):
        z0 = np.concatenate([guess_xs.reshape(-1), guess_us.reshape(-1)])
        t = time.perf_counter()
        sol = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=0, ubg=0)
        seconds = time.perf_counter() - t
        zs = np.array(sol["x"]).reshape(-1)
        xs, us = zs[:nz_x].reshape(N + 1, 4), zs[nz_x:].reshape(N, 1)
        return solver.stats(), seconds, xs, us

    return solve


def initial_guesses():
    """Named (xs, us) guesses for the open-loop solves."""
    rng = np.random.default_rng(0)
    hold = (np.tile(X0, (N + 1, 1)), np.zeros((N, 1)))
    line = (np.outer(np.linspace(1, 0, N + 1), X0), np.zeros((N, 1)))
    guesses = {"hold": hold, "line": line}
    for k in range(2):
        us = rng.uniform(-F_MAX, F_MAX, (N, 1))
        xs = [X0]
        for u in us:
            xs.append(rk4(xs[-1], u, DT, CART_MASS))
        guesses[f"random{k}"] = (np.array(xs), us)
    return guesses


def ipopt_open_loop(solve, guesses):
    runs, best = [], None
    for name, (xs0, us0) in guesses.items():
        stats, seconds, xs, us = solve(xs0, us0)
        cost = ocp_cost(xs, us)
        runs.append({
            "guess": name,
            "status": stats["return_status"],
            "iterations": int(stats["iter_count"]),
            "cost": cost,
            "max_rk4_defect": defect(xs, us),
            "solve_ms": seconds * 1e3,
        })
        if stats["success"] and (best is None or cost < best[0]):
            best = (cost, xs, us)
    return runs, best


# --- closed loops ---------------------------------------------------------

def shifted(xs, us):
    """The plan one interval on: last input held, last state repeated."""
    return np.vstack([xs[1:], xs[-1:]]), np.vstack([us[1:], us[-1:]])


def percentile_us(seconds, q):
    return float(np.percentile(np.array(seconds) * 1e6, q))


def closed_loop_summary(xs, us, times, statuses, extra):
    xs, us = np.array(xs), np.array(us)
    cost = sum(H * (x @ Q @ x + u @ R @ u) for x, u in zip(xs[:-1], us)) + xs[-1] @ Q @ xs[-1]
    t = np.arange(STEPS + 1) * H
    window = t >= t[-1] - HELD_WINDOW - 1e-9
    max_theta = float(np.max(np.abs(xs[window, 1])))
    summary = {
        "cost": float(cost),
        "max_abs_theta_last_0_5_s": max_theta,
        "swung_up_and_held": max_theta < HELD_THETA,
        "final_state": xs[-1].tolist(),
        "solves": len(statuses),
        "nonzero_status": sum(s != 0 for s in statuses),
    }
    for key, seconds in times.items():
        summary[f"{key}_median_us"] = percentile_us(seconds, 50)
        summary[f"{key}_p99_us"] = percentile_us(seconds, 99)
    summary.update(extra)
    return summary


def sqp_closed_loop(solver, cart_mass, plan, zero_first):
    """Converged SQP at every sample, applied at once; the first guess is the
    open-loop optimum (shifted when the first interval coasts)."""
    x, xs, us = X0, [X0], []
    if zero_first:
        x = plant(x, np.zeros(1), cart_mass)
        xs.append(x)
        us.append(np.zeros(1))
        plan = shifted(*plan)
    solver.reset()
    times = {"solve": [], "acados_solve": []}
    statuses, iterations = [], []
    while len(us) < STEPS:
        acados_set(solver, *plan)
        acados_fix_x0(solver, x)
        status, wall, inside = timed_solve(solver)
        times["solve"].append(wall)
        times["acados_solve"].append(inside)
        statuses.append(status)
        iterations.append(sqp_iterations(solver))
        plan = acados_get(solver)
        u = plan[1][0]
        x = plant(x, u, cart_mass)
        xs.append(x)
        us.append(u)
        plan = shifted(*plan)
    return closed_loop_summary(xs, us, times, statuses, {
        "sqp_iterations_median": float(np.median(iterations)),
        "sqp_iterations_max": max(iterations),
    })


def rti_closed_loop(solver, cart_mass, zero_first, shift):
    """acados' closed-loop example: a few full RTI iterations from the first
    state, then one preparation and one feedback phase per sample, the
    iterate carried over as it is; with shift, the iterate is first moved
    one interval on, as SQP's warm start is (untimed)."""
    x, xs, us = X0, [X0], []
    if zero_first:
        x = plant(x, np.zeros(1), cart_mass)
        xs.append(x)
        us.append(np.zeros(1))
    solver.reset()
    solver.options_set("rti_phase", 0)
    for _ in range(RTI_INITIAL_ITERATIONS):
        acados_fix_x0(solver, x)
        solver.solve()
    times = {key: [] for key in ("preparation", "feedback", "total",
                                 "acados_preparation", "acados_feedback")}
    statuses = []
    while len(us) < STEPS:
        if shift and len(statuses) > 0:
            acados_set(solver, *shifted(*acados_get(solver)))
        solver.options_set("rti_phase", 1)
        _, prep, acados_prep = timed_solve(solver)
        acados_fix_x0(solver, x)
        solver.options_set("rti_phase", 2)
        status, feedback, acados_feedback = timed_solve(solver)
        for key, seconds in zip(times, (prep, feedback, prep + feedback, acados_prep, acados_feedback)):
            times[key].append(seconds)
        statuses.append(status)
        u = solver.get(0, "u")
        x = plant(x, u, cart_mass)
        xs.append(x)
        us.append(u)
    return closed_loop_summary(xs, us, times, statuses, {})


# --- report ---------------------------------------------------------------

def table(result):
    ol = result["open_loop"]
    lines = [
        f"open loop J*: acados SQP {ol['acados_best_cost']:.13g}, IPOPT {ol['ipopt_best_cost']:.13g}, "
        f"best {ol['best_cost']:.13g} ({ol['best_solver']})",
        f"{'plant':<12} {'controller':<22} {'C':>12} {'max|th| 0.5s':>13} {'up':>4} "
        f"{'median us':>10} {'p99 us':>10}   (SQP: solve; RTI: preparation + feedback)",
    ]
    closed = result["closed_loop"]
    for plant_name in PLANTS:
        for name in closed["controllers"]:
            run = closed[plant_name][name]
            key = "solve" if "solve_median_us" in run else "total"
            lines.append(
                f"{plant_name:<12} {name:<22} {run['cost']:12.6g} {run['max_abs_theta_last_0_5_s']:13.3g} "
                f"{'yes' if run['swung_up_and_held'] else 'no':>4} "
                f"{run[key + '_median_us']:10.1f} {run[key + '_p99_us']:10.1f}"
            )
    return "\n".join(lines)


def write_csv(path, xs, us):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as out:
        out.write("i,p,theta,v,omega,F\n")
        for i, x in enumerate(xs):
            f = f"{us[i][0]:.17g}" if i < N else ""
            out.write(f"{i}," + ",".join(f"{v:.17g}" for v in x) + f",{f}\n")


def main():
    out = Path(sys.argv[1])
    csv = Path(sys.argv[2]) if len(sys.argv) > 2 else out.parent / "peer_cartpole_open_loop.csv"
    load_acados_libraries()
    with quiet():
        result = run_all(csv)
    result["made_by"] = "scripts/peer_cartpole.sh " + " ".join(sys.argv[1:])
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(table(result))


def run_all(csv):
    sqp, rti = acados_solver("SQP"), acados_solver("SQP_RTI")

    guesses = initial_guesses()
    ipopt_runs, (ipopt_cost, ipopt_xs, ipopt_us) = ipopt_open_loop(ipopt_solver(), guesses)
    acados_runs, acados_best = [], None
    for name, guess in [("zeros", None), *guesses.items()]:
        run, (xs, us) = acados_open_loop(sqp, name, guess)
        acados_runs.append(run)
        if run["status"] == 0 and (acados_best is None or run["cost"] < acados_best[0]):
            acados_best = (run["cost"], xs, us)
    best_solver, (best_cost, best_xs, best_us) = min(
        [("acados", acados_best), ("ipopt", (ipopt_cost, ipopt_xs, ipopt_us))], key=lambda s: s[1][0])
    write_csv(csv, best_xs, best_us)

    closed = {
        "controller_model_cart_mass": CART_MASS,
        "times": "us; time.perf_counter around the solver calls (RTI: preparation, feedback and their sum), "
                 "and acados_*: acados' own time_tot of the same calls",
        "swung_up_and_held": f"max |theta| over the last {HELD_WINDOW} s below {HELD_THETA} rad",
        "controllers": {
            "sqp_ideal": "acados SQP converged from x(t_k) at every t_k, u_0* applied at once over [t_k, t_k + h); "
                         "first guess the open-loop optimum, then the previous solution shifted",
            "sqp_zero_first": "the same with u = 0 over [0, h), the first solve from x(t_1) "
                              "(first guess the open-loop optimum shifted)",
            "rti": f"acados SQP_RTI as acados' closed-loop example: {RTI_INITIAL_ITERATIONS} full RTI "
                   "iterations from x(t_0), then one preparation and one feedback per sample, zero delay, "
                   "the iterate carried over unshifted",
            "rti_zero_first": f"the same with u = 0 over [0, h), the {RTI_INITIAL_ITERATIONS} iterations "
                              "and the first feedback from x(t_1)",
            "rti_shifted": "rti with the iterate shifted one interval before each preparation",
            "rti_shifted_zero_first": "rti_zero_first, likewise shifted",
        },
    }
    for plant_name, mass in PLANTS.items():
        closed[plant_name] = {
            "plant_cart_mass": mass,
            "sqp_ideal": sqp_closed_loop(sqp, mass, (best_xs, best_us), zero_first=False),
            "sqp_zero_first": sqp_closed_loop(sqp, mass, (best_xs, best_us), zero_first=True),
            "rti": rti_closed_loop(rti, mass, zero_first=False, shift=False),
            "rti_zero_first": rti_closed_loop(rti, mass, zero_first=True, shift=False),
            "rti_shifted": rti_closed_loop(rti, mass, zero_first=False, shift=True),
            "rti_shifted_zero_first": rti_closed_loop(rti, mass, zero_first=True, shift=True),
        }

    return {
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "packages": {name: version(name) for name in ("comma-deps-acados", "casadi", "numpy")},
        "acados": "as built in comma-deps-acados, which carries no version of acados' own",
        "machine": platform.processor() or platform.machine(),
        "load_average_1_5_15_min_after_run": list(os.getloadavg()),
        "problem": {
            "state": ["p", "theta", "v", "omega"],
            "input": ["F"],
            "cart_mass": CART_MASS, "pole_mass": POLE_MASS, "length": LENGTH, "gravity": GRAVITY,
            "N": N, "interval": DT, "discretization": "one classical RK4 step per interval, F held",
            "F_max": F_MAX, "Q": np.diag(Q).tolist(), "R": R[0].tolist(), "P": np.diag(P).tolist(),
            "cost": "J = sum_{i<N} interval (x_i' Q x_i + u_i' R u_i) + x_N' P x_N",
            "x0": X0.tolist(),
            "closed_loop": {
                "steps": STEPS, "sampling_period": H, "plant": "continuous dynamics, RK4 at 1 ms, F held",
                "plant_step": PLANT_DT, "heavy_cart_mass": HEAVY_CART_MASS,
                "cost": "C = sum_{k<100} h (x_k' Q x_k + u_k' R u_k) + x_100' Q x_100",
            },
        },
        "open_loop": {
            "acados": {
                "nlp_solver": "SQP, Gauss-Newton Hessian, merit backtracking, PARTIAL_CONDENSING_HPIPM (cond_N = N)",
                "integrator": "ERK, 4 stages, 1 step",
                "cost": "LINEAR_LS, W = 2 diag(Q, R) (acados scales it by the time step), W_e = 2 P",
                "tol_stat_eq_ineq_comp": TOL, "qp_tol": QP_TOL, "max_iter": SQP_MAX_ITER,
                "runs": acados_runs,
            },
            "ipopt": {
                "transcription": "multiple shooting, exact Hessian",
                "tol": IPOPT_TOL,
                "runs": ipopt_runs,
            },
            "acados_best_cost": acados_best[0],
            "ipopt_best_cost": ipopt_cost,
            "best_solver": best_solver,
            "best_cost": best_cost,
            "best_u0": float(best_us[0][0]),
            "trajectory_csv": csv.name,
        },
        "closed_loop": closed,
    }


if __name__ == "__main__":
    main()
