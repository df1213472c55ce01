#!/usr/bin/env python3
"""Peer solvers on rhcd's direct unicycle OCP and on the cart-pole's: IPOPT
and fatrop (CasADi, multiple shooting, exact Hessian, tol 1e-8), each from
several initial guesses; writes the best cost and u*_0 of every case as JSON.

The OCP is written here from its definition, not from rhcd's code:
  state s = (x, y, theta, v, omega), input u = (F, tau), one RK4 step of the
  grid step per step with u held; output point y(s) = (x + la cos th,
  v cos th - la omega sin th, y + la sin th, v sin th + la omega cos th);
  J = sum_i dt (y_i' Q y_i + u_i' R u_i) + y_N' P y_N, with P from Chen and
  Allgower's Lyapunov equation on the output point's double integrator
  (the LQR gain from the CARE with the same Q and R), margin kappa.

  The cart-pole (p, theta, v, omega; theta = 0 upright; input F, |F| <= 80):
  the acados example's dynamics (scripts/peer_cartpole.py), one RK4 step of
  0.02 s per step, N = 40, J = sum_i 0.02 (x_i' Q x_i + u_i' R u_i) + x_N' Q x_N.
  On a rail: the same with -0.5 <= p_i <= 0.5 for i = 1..N (x0 is given).

  The kinematic unicycle in a corridor (a mobile base commanded by velocities):
  s = (x, y, theta), u = (v, omega), x' = v cos theta, y' = v sin theta,
  theta' = omega, one RK4 step of 0.05 s per step with u held, N = 40; output
  point p(s) = (x + la cos theta, y + la sin theta), la = 0.25, set point
  p_ref = (1, 1) (u_ref = 0); J = sum_i 0.05 ((p(s_i) - p_ref)' (p(s_i) -
  p_ref) + 0.1 u_i' u_i) + 5 |p(s_N) - p_ref|^2 (the stage cost at the grid
  state, not integrated); |v| <= 1, |omega| <= 2, and y_min <= y_i <= y_max
  for i = 1..N (s_0 is given).
  Around an obstacle: the same without walls, and instead the base (x, y),
  not the point ahead, out of a disc of centre (cx, cy) and radius r:
  g(s_i) = r^2 - (x_i - cx)^2 - (y_i - cy)^2 <= 0 for i = 1..N (s_0 is given,
  outside the disc).

  The planar quadrotor of examples/planar_quadrotor.rs with the [model] and
  [ocp] of examples/planar_quadrotor.toml, as rhcd plans on it (ModelCost,
  Rk4, terminal kind "lqr"): s = (x, y, phi, vx, vy, omega), u = the two
  rotor thrusts, x'' = -(u1 + u2) sin phi / m, y'' = (u1 + u2) cos phi / m - g,
  phi'' = l (u2 - u1) / J with m = 1, J = 0.02 (the model's; the plant's is
  0.025), l = 0.2, g = 9.81; one RK4 step of 0.05 s per step with u held,
  N = 30; x_ref = (x_s, y_s, 0, 0, 0, 0) (hover at the set point), u_ref =
  (mg/2, mg/2); J = sum_i 0.05 ((s_i - x_ref)' Q (s_i - x_ref) + (u_i -
  u_ref)' R (u_i - u_ref)) + (s_N - x_ref)' P (s_N - x_ref), Q = diag(10, 10,
  1, 1, 1, 0.1), R = diag(0.1, 0.1), P the CARE solution of the linearization
  at hover with the same Q and R (no factor on the terminal term);
  0 <= u_i <= 10; the floor: both rotors above y = 0, g(s_i) = (-(y_i -
  l sin phi_i), -(y_i + l sin phi_i)) <= 0 for i = 1..N (s_0 is given).

  The kinematic bicycle in a lane (model "lane_car"), as rhcd plans on it
  (ModelCost, Rk4, terminal kind "matrix": P on the output, no factor):
  s = (x, y, psi, v), u = (a, delta), x' = v cos psi, y' = v sin psi,
  psi' = v tan(delta) / L, v' = a, L = 2.5; one RK4 step of 0.05 s per step
  with u held, N = 60 (3 s); output y(s) = (x + la cos psi, y + la sin psi,
  v), la = 1; set point (r_x, r_y): x_ref = (r_x - la, r_y, 0, 0) (at rest,
  heading 0), y_ref = (r_x, r_y, 0), u_ref = 0; J = sum_i 0.05 (|y(s_i) -
  y_ref|_Q^2 + |u_i|_R^2) + |y(s_N) - y_ref|_P^2, Q = diag(1, 1, 0.1),
  R = diag(0.1, 1), P = diag(5, 5, 1); -4 <= a <= 2, |delta| <= 0.6; the
  lane -1 <= y_i <= 1 for i = 1..N; the lateral acceleration g(s_i, u_i) =
  (v_i^2 tan(delta_i) / L - 2, -v_i^2 tan(delta_i) / L - 2) <= 0 for
  i = 0..N-1 (s_0 is given).

    python scripts/peer_nmpc.py OUT.json [--times] [--set paper|random|cartpole|rail|corridor|obstacle|quadrotor|car]
    (scripts/peer_nmpc.sh makes the venv)

--set paper (the default): the eight named unicycle cases; random: 24 unicycle
cases drawn with a fixed seed (output point in [-8, 8]^2, its velocity in
[-4, 4]^2, heading uniform; N = 100 and 200, with and without bounds, six of
each); cartpole: 8 cart-pole cases drawn with a fixed seed around hanging
(p in [-1, 1], theta in pi +- 1, velocities in [-1, 1]); rail: the cart-pole
on the rail from the acados example's x0 (hanging at rest at p = 0) and from 8
states drawn with a fixed seed (p in [-0.3, 0.3], theta in pi +- 1, velocities
in [-1, 1]). A swing-up on so short a rail has many local optima, so the rail
set's best is the best of many more guesses (random, bang-bang, pumping), and
its JSON also holds the best trajectory's p and F (best_p, best_u); corridor:
the unicycle in a corridor from six named states (corridor-top: only an
upper wall, y <= 1.01; corridor-a, corridor-c) and from 6 drawn with a fixed
seed (x in [-3, -1], y in [0, 0.9], heading uniform; y in [-0.2, 1]), with
many guesses too (random inputs uniform on the bounds, constant inputs), and
its JSON holds the walls (y_min, y_max; null for none) and the best
trajectory (best_x, N + 1 states; best_u, N inputs); obstacle: the
unicycle around a disc from four named states and four drawn with a fixed seed
(x in [-2.5, -1.5], y in [0, 2], heading within 0.6 of the way to the set
point), each disc (r in [0.25, 0.5]) across the straight way from the base to
its rest position (the model's equilibrium, la behind p_ref at heading 0),
slightly off it, clear of the start and of every rest position (la around
p_ref) by 0.2 or more; IPOPT only (its return status is kept per run, and only
a Solve_Succeeded run counts), from the corridor's guesses and from paths of
states bent around either side of the disc (forward and reverse, two margins,
two paces); its JSON holds the disc (obstacle: cx, cy, r), the best trajectory
as the corridor's, the largest g(s_i) on it (best_max_g), how many guesses
reached the best (within 1e-7 relative; guesses_at_best), and the same case
without the disc (free: its best cost and the largest g on its best
trajectory, > 0 where the disc is active); quadrotor: the planar quadrotor
near the floor, 8 named cases: quad-shipped (examples/planar_quadrotor.toml
as shipped: at rest at the origin, on the floor, set point its first
waypoint (1, 1); IPOPT's optimum 11.6705661 with the floor, 11.5946269
without, where rhcd solve reports 11.67050824 (its augmented Lagrangian
meets the floor to its 1e-4 tolerance, 3.3e-5 below it at s_1, and reports
J plus the penalty) and about 11.5946) and 7 starting at rest on the floor or
low above it (some tilted or moving) with set points low to the side, the
floor active in every one; IPOPT only, with bound_relax_factor 0 (the
bounds and the floor exactly, not relaxed by 1e-8), each case first without
the floor (free), then with it from the same guesses plus the free optimum
as it is and clipped to the floor (quadrotor_guesses: hover held or at
x_ref, straight lines to x_ref, no and full thrust, 12 uniform on the
bounds); only a Solve_Succeeded run counts. Its JSON holds the OCP (ocp: the
parameters, weights, bounds and P) and per case the set point, the runs
(guess, cost, iterations, solve_ms, status), the best (best_cost, best_u0,
best_guess, best_iterations, best_x: N + 1 states, best_u: N inputs), its
largest g (best_max_g <= 1e-6, checked) and lowest rotor (best_min_height)
on s_1 .. s_N, the grid states with a rotor on the floor (floor_contact),
guesses_at_best (within 1e-7 relative), and free (its best cost, u0 and
guess, its lowest rotor on s_1 .. s_N, min_height, < 0 where the floor is
active, floor_active, and its runs); car: the bicycle in its lane, 8 named cases (car_cases):
car-check (s_0 = (0, -0.5, 0, 5), r = (12, 0.5); IPOPT's optimum
90.36157363 with the lane and the lateral limit, 90.34929810 with neither,
where rhcd reports 90.36157354988356 and 90.3492980065324), two lane
changes at speed (the lateral limit active), five heading toward the lane's
edge at 4 to 7 m/s (both active: with the lateral limit the car turns too
slowly to keep the lane without braking). Within these starts (|y| <= 0.8,
|psi| <= 0.3, v <= 8) the free optimum, steering at once, never leaves the
lane; so the lane counts as active where the optimum without the lane (the
lateral limit kept) leaves it, the lateral limit where the optimum without
it (the lane kept) exceeds it. IPOPT only, bound_relax_factor 0, each case
solved free (neither constraint), without the lane and without the lateral
limit, then with both, from the same guesses (car_guesses: the state held
with zero input, straight lines to x_ref over the horizon and its first
half, rolled on at v_0, 6 uniform on the bounds) plus, for the last, each
relaxed optimum as it is and clipped into the lane; only a Solve_Succeeded
run counts. Its JSON holds the OCP (ocp) and per case the set point and
x_ref, the runs (guess, cost, iterations, solve_ms, status), the best
(best_cost, best_u0, best_guess, best_iterations, best_x: N + 1 states,
best_u: N inputs), its largest |y_i| (i = 1..N) and |v_i^2 tan(delta_i) / L|
(i = 0..N-1; best_max_abs_y, best_max_abs_lateral, checked to 1e-6), where
they bind (lane_contact, lateral_contact), active (lane, lateral,
free_leaves_lane, free_exceeds_lateral), guesses_at_best (within 1e-7
relative), and free, no_lane, no_lateral (each its best cost, u0, guess,
iterations, max_abs_y, max_abs_lateral and runs).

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



def random_cases(seed=20261216, count=24):
    """Unicycle cases drawn uniformly: (name, output point, heading, N, bounded)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        n, bounded = (100, 200)[k % 2], (k // 2) % 2 == 1
        px, py = rng.uniform(-8.0, 8.0, 2)
        vx, vy = rng.uniform(-4.0, 4.0, 2)
        th = rng.uniform(-math.pi, math.pi)
        name = f"random{k:02}-N{n}" + ("-bounded" if bounded else "")
        out.append((name, [float(px), float(vx), float(py), float(vy)], float(th), n, bounded))
    return out


CP_MASSES, CP_LENGTH, CP_GRAVITY = (1.0, 0.1), 0.8, 9.81
CP_Q = np.diag([1e3, 1e3, 1e-2, 1e-2])
CP_R = np.array([[1e-2]])
CP_DT, CP_N, CP_FMAX = 0.02, 40, 80.0
RAIL_PMAX = 0.5

CO_LA, CO_DT, CO_N = 0.25, 0.05, 40
CO_PREF = np.array([1.0, 1.0])
CO_Q, CO_R, CO_P = np.eye(2), 0.1 * np.eye(2), 5.0 * np.eye(2)
CO_BOUNDS = ([-1.0, -2.0], [1.0, 2.0])
# The model's equilibrium at p_ref (rhcd's KinematicUnicycle::equilibrium):
# heading 0, the base la behind.
CO_REST = CO_PREF - np.array([CO_LA, 0.0])
OB_CLEAR = 0.2

# The planar quadrotor of examples/planar_quadrotor.rs with the [model] of
# examples/planar_quadrotor.toml (mass m, inertia J, arm l, gravity g; the
# model's J, not the plant's 0.025).
QU_MASS, QU_INERTIA, QU_ARM, QU_GRAVITY = 1.0, 0.02, 0.2, 9.81
QU_DT, QU_N = 0.05, 30
QU_Q = np.diag([10.0, 10.0, 1.0, 1.0, 1.0, 0.1])
QU_R = np.diag([0.1, 0.1])
QU_BOUNDS = ([0.0, 0.0], [10.0, 10.0])
QU_HOVER = np.full(2, QU_MASS * QU_GRAVITY / 2)

# The kinematic bicycle in a lane (model "lane_car"): wheelbase L, the point
# la ahead, RK4 of 0.05 s, N = 60 (3 s).
CA_WHEELBASE, CA_LA, CA_DT, CA_N = 2.5, 1.0, 0.05, 60
CA_Q = np.diag([1.0, 1.0, 0.1])
CA_R = np.diag([0.1, 1.0])
CA_P = np.diag([5.0, 5.0, 1.0])
CA_BOUNDS = ([-4.0, -0.6], [2.0, 0.6])
CA_LANE = 1.0
CA_LAT_MAX = 2.0


def cartpole_cases(seed=4040, count=8):
    """Cart-pole cases around hanging: (name, state, N)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        p, dth, v, om = rng.uniform(-1.0, 1.0, 4)
        out.append((f"cartpole{k:02}", [float(p), float(math.pi + dth), float(v), float(om)], CP_N))
    return out


def rail_cases(seed=5050, count=8):
    """Cart-pole cases on the rail: the acados example's x0, then drawn around
    hanging with p well inside the rail: (name, state, N)."""
    rng = np.random.default_rng(seed)
    out = [("rail-acados", [0.0, math.pi, 0.0, 0.0], CP_N)]
    for k in range(count):
        p = rng.uniform(-0.3, 0.3)
        dth, v, om = rng.uniform(-1.0, 1.0, 3)
        out.append((f"rail{k:02}", [float(p), float(math.pi + dth), float(v), float(om)], CP_N))
    return out


def corridor_cases(seed=7070, count=6):
    """The unicycle in a corridor: six named (the last three with a wall the
    best path runs along), then drawn left of the set point between the
    walls: (name, state, y_min, y_max, N)."""
    rng = np.random.default_rng(seed)
    out = [("corridor-top", [-2.0, 1.0, 0.5], -math.inf, 1.01, CO_N),
           ("corridor-a", [-2.0, 0.0, 1.2], -0.2, 1.0, CO_N),
           ("corridor-c", [-1.0, -0.1, 3.0], -0.2, 1.1, CO_N),
           ("corridor-low", [-2.0, 1.0, -1.0], 0.8, 1.2, CO_N),
           ("corridor-narrow", [-2.0, 1.0, -1.0], 0.9, 1.1, CO_N),
           ("corridor-up", [-1.5, 0.9, 1.2], 0.7, 1.05, CO_N)]
    for k in range(count):
        x = rng.uniform(-3.0, -1.0)
        y = rng.uniform(0.0, 0.9)
        th = rng.uniform(-math.pi, math.pi)
        out.append((f"corridor{k:02}", [float(x), float(y), float(th)], -0.2, 1.0, CO_N))
    return out


def obstacle_cases(seed=9090, count=4):
    """The unicycle around a disc: four named, then drawn left of the set
    point, each disc slightly off the straight way from the base to its rest
    position: (name, state, (cx, cy, r), N)."""
    out = [("obstacle-ahead", [-2.0, 1.0, 0.0], (-1.2, 0.95, 0.35), CO_N),
           ("obstacle-config", [-2.0, 1.0, 0.5], (-1.0, 1.08, 0.3), CO_N),
           ("obstacle-diag", [-1.5, -0.5, 0.6], (-0.75, 0.02, 0.4), CO_N),
           ("obstacle-reverse", [-1.6, 1.2, math.pi], (-0.9, 1.1, 0.25), CO_N)]
    rng = np.random.default_rng(seed)
    while len(out) < 4 + count:
        a = np.array([rng.uniform(-2.5, -1.5), rng.uniform(0.0, 2.0)])
        way = CO_REST - a
        d = way / np.linalg.norm(way)
        th = math.atan2(d[1], d[0]) + rng.uniform(-0.6, 0.6)
        # Within reach (N steps at |v| <= 1): 0.6 to 1.1 m along the way.
        along = rng.uniform(0.6, 1.1)
        off = rng.choice([-1.0, 1.0]) * rng.uniform(0.03, 0.12)
        r = rng.uniform(0.25, 0.5)
        c = a + along * d + off * np.array([-d[1], d[0]])
        if not obstacle_clear(a, c, r):
            continue
        k = len(out) - 4
        out.append((f"obstacle{k:02}", [float(a[0]), float(a[1]), float(th)],
                    (float(c[0]), float(c[1]), float(r)), CO_N))
    for _, s0, (cx, cy, r), _ in out:
        assert obstacle_clear(np.array(s0[:2]), np.array([cx, cy]), r)
    return out


def obstacle_clear(base, c, r):
    """The start's base, and every rest position (la around p_ref, so the
    model's equilibrium too), OB_CLEAR or more outside the disc."""
    return (np.linalg.norm(base - c) >= r + OB_CLEAR
            and np.linalg.norm(CO_PREF - c) >= r + CO_LA + OB_CLEAR)


def quadrotor_cases():
    """The planar quadrotor near the floor: the shipped case, then starts at
    rest on the floor or low above it (some tilted, some moving) with set
    points low to the side: (name, state, set point (x, y), N). Every start
    has both rotors on or above the floor."""
    out = [("quad-shipped", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], (1.0, 1.0), QU_N),
           ("quad-right-low", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], (1.0, 0.2), QU_N),
           ("quad-left-low", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], (-1.0, 0.2), QU_N),
           ("quad-hop", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], (0.5, 0.05), QU_N),
           ("quad-left-falling", [0.0, 0.05, 0.0, 0.0, -0.5, 0.0], (-0.8, 0.3), QU_N),
           ("quad-tilted", [0.0, 0.08, 0.1, 0.0, 0.0, 0.0], (1.0, 0.2), QU_N),
           ("quad-sinking", [0.2, 0.1, -0.05, 0.3, -0.3, 0.0], (-1.0, 0.2), QU_N),
           ("quad-drift", [-0.3, 0.04, 0.05, 0.4, -0.1, 0.3], (0.8, 0.1), QU_N)]
    for name, s0, _, _ in out:
        assert quadrotor_min_height(np.array(s0)[:, None]) >= 0.0, name
    return out


def quadrotor_f(s, u):
    """ẍ = −(u₁ + u₂) sin φ / m, ÿ = (u₁ + u₂) cos φ / m − g, φ̈ = l (u₂ − u₁) / J."""
    thrust = u[0] + u[1]
    return ca.vertcat(s[3], s[4], s[5], -thrust * ca.sin(s[2]) / QU_MASS,
                      thrust * ca.cos(s[2]) / QU_MASS - QU_GRAVITY,
                      (u[1] - u[0]) * (QU_ARM / QU_INERTIA))


def quadrotor_terminal_weight():
    """rhcd's ocp.terminal.kind = "lqr" (assemble/named.rs): the CARE solution
    of the linearization at hover (any set point: f does not depend on x, y),
    with Q_x = C'QC = Q (the output is the state) and R; phi = e' P e."""
    a = np.zeros((6, 6))
    a[0, 3] = a[1, 4] = a[2, 5] = 1.0
    a[3, 2] = -2 * QU_HOVER[0] / QU_MASS
    b = np.zeros((6, 2))
    b[4] = 1.0 / QU_MASS
    b[5] = [-QU_ARM / QU_INERTIA, QU_ARM / QU_INERTIA]
    return care(a, b, QU_Q, QU_R)


def quadrotor_heights(xs):
    """The two rotors' heights y -+ l sin phi on the states xs (nx by k)."""
    xs = np.asarray(xs)
    return np.vstack([xs[1] - QU_ARM * np.sin(xs[2]), xs[1] + QU_ARM * np.sin(xs[2])])


def quadrotor_min_height(xs):
    return float(np.min(quadrotor_heights(xs)))



def car_cases():
    """The car in its lane: the check case (rhcd's 90.36157354988356 with the
    lane and the lateral limit, 90.3492980065324 with neither), then moving
    in the lane (4 to 8 m/s, headings within 0.3 rad, |y| <= 0.8) with set
    points 10 to 14 m ahead (|r_y| <= 0.9): two lane changes where only the
    lateral limit is active, and five heading toward the lane's edge at
    speed where the lateral limit (slow turns at speed) makes the lane
    active too: (name, state (x, y, psi, v), set point (r_x, r_y), N)."""
    return [("car-check", [0.0, -0.5, 0.0, 5.0], (12.0, 0.5), CA_N),
            ("car-change-fast", [0.0, -0.8, 0.0, 8.0], (14.0, 0.9), CA_N),
            ("car-change-down", [0.0, 0.7, 0.1, 7.0], (10.0, -0.9), CA_N),
            ("car-edge-slow", [0.0, 0.6, 0.3, 4.0], (12.0, 0.8), CA_N),
            ("car-edge-up", [0.0, 0.3, 0.3, 6.0], (12.0, 0.8), CA_N),
            ("car-edge-fast", [0.0, 0.2, 0.3, 7.0], (12.0, 0.6), CA_N),
            ("car-edge-down", [0.0, -0.4, -0.3, 5.5], (10.0, -0.5), CA_N),
            ("car-edge-centre", [0.0, 0.0, 0.3, 7.0], (14.0, 0.2), CA_N)]


def car_f(s, u):
    """x' = v cos psi, y' = v sin psi, psi' = v tan(delta) / L, v' = a."""
    return ca.vertcat(s[3] * ca.cos(s[2]), s[3] * ca.sin(s[2]),
                      s[3] * ca.tan(u[1]) / CA_WHEELBASE, u[0])


def car_output(s):
    """y(s) = (x + la cos psi, y + la sin psi, v)."""
    return ca.vertcat(s[0] + CA_LA * ca.cos(s[2]), s[1] + CA_LA * ca.sin(s[2]), s[3])


def car_lateral(xs, us):
    """v_i^2 tan(delta_i) / L, i = 0..N-1, on the states xs and inputs us."""
    return np.asarray(xs)[3, :-1] ** 2 * np.tan(np.asarray(us)[1]) / CA_WHEELBASE

def cartpole_f(s, u):
    big_m, m = CP_MASSES
    l, g = CP_LENGTH, CP_GRAVITY
    th, v, om, force = s[1], s[2], s[3], u[0]
    sn, c = ca.sin(th), ca.cos(th)
    d = big_m + m - m * c * c
    pdd = (-m * l * sn * om * om + m * g * c * sn + force) / d
    tdd = (-m * l * c * sn * om * om + force * c + (big_m + m) * g * sn) / (l * d)
    return ca.vertcat(v, om, pdd, tdd)


def kinematic_f(s, u):
    return ca.vertcat(u[0] * ca.cos(s[2]), u[0] * ca.sin(s[2]), u[1])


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
QU_P = quadrotor_terminal_weight()


def f(s, u):
    return ca.vertcat(s[3] * ca.cos(s[2]), s[3] * ca.sin(s[2]), s[4], u[0] / M, u[1] / J)


def rk4(s, u, dt, f=f):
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


class Unicycle:
    """rhcd's direct unicycle OCP."""
    nx, nu = 5, 2
    lo, hi = BOUNDS
    random_scale = [[2.0], [0.5]]

    def __init__(self, n):
        self.n, self.dt = n, HORIZON / n

    def step(self, s, u):
        return rk4(s, u, self.dt)

    def stage(self, s, u):
        y = output(s)
        return self.dt * (ca.mtimes([y.T, Q, y]) + ca.mtimes([u.T, R, u]))

    def terminal(self, s):
        y = output(s)
        return ca.mtimes([y.T, P, y])


class CartPole:
    """The cart-pole's swing-up OCP (bounded always)."""
    nx, nu = 4, 1
    lo, hi = [-CP_FMAX], [CP_FMAX]
    random_scale = [[20.0]]

    def __init__(self, n):
        self.n, self.dt = n, CP_DT

    def step(self, s, u):
        return rk4(s, u, self.dt, cartpole_f)

    def stage(self, s, u):
        return self.dt * (ca.bilin(CP_Q, s) + ca.bilin(CP_R, u))

    def terminal(self, s):
        return ca.bilin(CP_Q, s)


class Rail(CartPole):
    """The cart-pole's swing-up OCP on a rail, |p_i| <= p_max for i = 1..N."""
    p_max = RAIL_PMAX
    # (state component, lower, upper) bounded at x_1 .. x_N.
    state_bound = (0, -RAIL_PMAX, RAIL_PMAX)

    def more_guesses(self, hold):
        return rail_guesses(self, hold)


class Corridor:
    """The kinematic unicycle's OCP in a corridor, y_min <= y_i <= y_max for
    i = 1..N (bounded always)."""
    nx, nu = 3, 2
    lo, hi = CO_BOUNDS
    random_scale = [[0.5], [1.0]]

    def __init__(self, n, y_min, y_max):
        self.n, self.dt = n, CO_DT
        self.state_bound = (1, y_min, y_max)

    def step(self, s, u):
        return rk4(s, u, self.dt, kinematic_f)

    def error(self, s):
        return ca.vertcat(s[0] + CO_LA * ca.cos(s[2]), s[1] + CO_LA * ca.sin(s[2])) - CO_PREF

    def stage(self, s, u):
        return self.dt * (ca.bilin(CO_Q, self.error(s)) + ca.bilin(CO_R, u))

    def terminal(self, s):
        return ca.bilin(CO_P, self.error(s))

    def more_guesses(self, hold):
        return corridor_guesses(self, hold)


class Obstacle(Corridor):
    """The kinematic unicycle's OCP around a disc, g(s_i) <= 0 for i = 1..N
    (bounded always, no walls); obstacle None: the same without the disc."""

    def __init__(self, n, obstacle):
        self.n, self.dt = n, CO_DT
        self.obstacle = obstacle

    def path_constraint(self, s):
        """g(s) = r^2 - (x - cx)^2 - (y - cy)^2 (<= 0 outside the disc)."""
        cx, cy, r = self.obstacle
        return r * r - (s[0] - cx) ** 2 - (s[1] - cy) ** 2

    def has_path(self):
        return self.obstacle is not None

    def more_guesses(self, hold):
        return corridor_guesses(self, hold) + detour_guesses(self, hold[:, 0])


class Quadrotor:
    """rhcd's OCP of the planar quadrotor (examples/planar_quadrotor.toml):
    relative to hover at the set point, x_ref = (x_s, y_s, 0, 0, 0, 0),
    u_ref = (mg/2, mg/2); ModelCost's stage cost dt (|x - x_ref|_Q^2 +
    |u - u_ref|_R^2) and terminal |x_N - x_ref|_P^2 (no factor); 0 <= u <= 10;
    with the floor, g(s_i) = -(y_i -+ l sin phi_i) <= 0 for i = 1..N (s_0 is
    given); floor False: the same without it."""
    nx, nu = 6, 2
    lo, hi = QU_BOUNDS
    ipopt_options = {"bound_relax_factor": 0.0}

    def __init__(self, n, setpoint, floor=True):
        self.n, self.dt = n, QU_DT
        self.x_ref = np.array([setpoint[0], setpoint[1], 0.0, 0.0, 0.0, 0.0])
        self.floor = floor

    def has_path(self):
        return self.floor

    def step(self, s, u):
        return rk4(s, u, self.dt, quadrotor_f)

    def stage(self, s, u):
        return self.dt * (ca.bilin(QU_Q, s - self.x_ref) + ca.bilin(QU_R, u - QU_HOVER))

    def terminal(self, s):
        return ca.bilin(QU_P, s - self.x_ref)

    def path_constraint(self, s):
        """g(s) = (-(y - l sin phi), -(y + l sin phi)) (<= 0: both rotors
        above the floor y = 0)."""
        return ca.vertcat(-(s[1] - QU_ARM * ca.sin(s[2])), -(s[1] + QU_ARM * ca.sin(s[2])))



class Car:
    """rhcd's OCP of the kinematic bicycle "lane_car" (ModelCost, Rk4,
    terminal kind "matrix": P on the output): x_ref = (r_x - la, r_y, 0, 0)
    (at rest, heading 0, the point ahead at the set point), u_ref = 0;
    stage cost dt (|y(s) - y_ref|_Q^2 + |u|_R^2), terminal |y(s_N) -
    y_ref|_P^2 (no factor); -4 <= a <= 2, |delta| <= 0.6; with the lane,
    -1 <= y_i <= 1 for i = 1..N; with the lateral limit, g(s_i, u_i) =
    (v_i^2 tan(delta_i) / L - 2, -v_i^2 tan(delta_i) / L - 2) <= 0 for
    i = 0..N-1 (at i = 0 on u_0, v_0 given)."""
    nx, nu = 4, 2
    lo, hi = CA_BOUNDS
    ipopt_options = {"bound_relax_factor": 0.0}

    def __init__(self, n, setpoint, lane=True, lateral=True):
        self.n, self.dt = n, CA_DT
        self.x_ref = np.array([setpoint[0] - CA_LA, setpoint[1], 0.0, 0.0])
        self.y_ref = np.array([setpoint[0], setpoint[1], 0.0])
        self.lane, self.lateral = lane, lateral
        if lane:
            self.state_bound = (1, -CA_LANE, CA_LANE)

    def step(self, s, u):
        return rk4(s, u, self.dt, car_f)

    def stage(self, s, u):
        return self.dt * (ca.bilin(CA_Q, car_output(s) - self.y_ref) + ca.bilin(CA_R, u))

    def terminal(self, s):
        return ca.bilin(CA_P, car_output(s) - self.y_ref)

    def has_stage_constraint(self):
        return self.lateral

    def stage_constraint(self, s, u):
        lat = s[3] ** 2 * ca.tan(u[1]) / CA_WHEELBASE
        return ca.vertcat(lat - CA_LAT_MAX, -lat - CA_LAT_MAX)

def build(ocp, bounded, solver):
    """The NLP in multiple-shooting form, variables interleaved stage by stage
    (x0, u0, x1, u1, ..., xN) and each stage's constraints in order (its
    dynamics, then its input bounds, then its constraint on (x_i, u_i) (the
    car's lateral limit, i = 0..N-1) if any, then its state's bound (rail,
    corridor, the car's lane) or path constraint (obstacle) if any; x_N's
    last), which is what fatrop's
    structure detection reads (a bound on x_i before x_{i+1}'s dynamics, or
    on x_{i+1} in stage i, it rejects); expanded to SX for both solvers. An
    infinite side of a state bound is left out (a one-sided constraint)."""
    n = ocp.n
    state_bound = getattr(ocp, "state_bound", None)
    path = ocp.has_path() if hasattr(ocp, "has_path") else False
    stage_path = ocp.has_stage_constraint() if hasattr(ocp, "has_stage_constraint") else False
    opti = ca.Opti()

    def bound_state(s):
        j, lo, hi = state_bound
        if math.isinf(lo):
            opti.subject_to(s[j] <= hi)
        elif math.isinf(hi):
            opti.subject_to(s[j] >= lo)
        else:
            opti.subject_to(opti.bounded(lo, s[j], hi))

    xs, us = [], []
    for i in range(n):
        xs.append(opti.variable(ocp.nx))
        us.append(opti.variable(ocp.nu))
    xs.append(opti.variable(ocp.nx))
    x0 = opti.parameter(ocp.nx)
    cost = 0
    opti.subject_to(xs[0] == x0)
    for i in range(n):
        opti.subject_to(xs[i + 1] == ocp.step(xs[i], us[i]))
        if bounded:
            for j in range(ocp.nu):
                opti.subject_to(opti.bounded(ocp.lo[j], us[i][j], ocp.hi[j]))
        if stage_path:
            opti.subject_to(ocp.stage_constraint(xs[i], us[i]) <= 0)
        if state_bound is not None and i > 0:
            bound_state(xs[i])
        if path and i > 0:
            opti.subject_to(ocp.path_constraint(xs[i]) <= 0)
        cost += ocp.stage(xs[i], us[i])
    if state_bound is not None:
        bound_state(xs[n])
    if path:
        opti.subject_to(ocp.path_constraint(xs[n]) <= 0)
    opti.minimize(cost + ocp.terminal(xs[n]))
    common = {"expand": True, "print_time": False}
    if solver == "ipopt":
        opti.solver("ipopt", common, {"print_level": 0, "tol": 1e-8, "max_iter": 3000,
                                      **getattr(ocp, "ipopt_options", {})})
    else:
        opti.solver("fatrop", {**common, "structure_detection": "auto", "debug": False,
                               "fatrop": {"print_level": 0, "tol": 1e-8, "max_iter": 3000}})
    return opti, ca.horzcat(*xs), ca.horzcat(*us), x0


def guesses(ocp, s0, rng):
    """Initial guesses: the states held at x0 (zero inputs); zero; a straight
    line to the origin; two random input sequences with the states held; on
    a rail, in a corridor or around an obstacle, its set's guesses too, all
    clipped to the input bounds and the state's bound (if any)."""
    n, nx, nu = ocp.n, ocp.nx, ocp.nu
    hold = np.tile(np.array(s0)[:, None], (1, n + 1))
    line = np.array([np.linspace(v, 0.0, n + 1) for v in s0])
    out = [("hold", hold, np.zeros((nu, n))), ("zero", np.zeros((nx, n + 1)), np.zeros((nu, n))),
           ("line", line, np.zeros((nu, n)))]
    for k in range(2):
        gu = rng.normal(0, ocp.random_scale, (nu, n))
        if ocp.nu == 1:
            gu = np.clip(gu, ocp.lo[0], ocp.hi[0])
        out.append((f"random{k}", hold, gu))
    if not hasattr(ocp, "more_guesses"):
        return out
    out += ocp.more_guesses(hold)
    lo, hi = np.array(ocp.lo)[:, None], np.array(ocp.hi)[:, None]
    state_bound = getattr(ocp, "state_bound", None)
    if state_bound is None:
        return [(g, gx, np.clip(gu, lo, hi)) for g, gx, gu in out]
    j, s_lo, s_hi = state_bound
    return [(g, np.vstack([gx[:j], np.clip(gx[j:j + 1], s_lo, s_hi), gx[j + 1:]]), np.clip(gu, lo, hi))
            for g, gx, gu in out]


def rail_guesses(ocp, hold, seed=6060, count=24):
    """The rail's many local optima need many starts: random inputs uniform on
    the bounds, bang-bang (full force one way for k steps, then the other) and
    energy pumping (a full-force square wave of a few periods), each of both
    signs, the states held. Own seed, so that both solvers get the same."""
    rng = np.random.default_rng(seed)
    n, fmax = ocp.n, ocp.hi[0]
    i = np.arange(n)
    out = [(f"uniform{k:02}", hold, rng.uniform(-fmax, fmax, (1, n))) for k in range(count)]
    for sign, tag in ((1.0, "+"), (-1.0, "-")):
        for k in (3, 5, 8, 12, 20):
            out.append((f"bang{tag}{k}", hold, sign * fmax * np.where(i < k, 1.0, -1.0)[None]))
        for period in (8, 12, 16, 20, 24):
            wave = np.sign(np.sin(2 * math.pi * (i + 0.5) / period))
            out.append((f"pump{tag}{period}", hold, sign * fmax * wave[None]))
    return out


def corridor_guesses(ocp, hold, seed=8080, count=24):
    """The corridor's starts: random inputs uniform on the bounds, and the
    constant inputs v = +-1 (forward, reverse) with omega = -1, 0, 1, the
    states held. Own seed, so that both solvers get the same."""
    rng = np.random.default_rng(seed)
    n = ocp.n
    lo, hi = np.array(ocp.lo)[:, None], np.array(ocp.hi)[:, None]
    out = [(f"uniform{k:02}", hold, rng.uniform(lo, hi, (ocp.nu, n))) for k in range(count)]
    for v, tag in ((1.0, "fwd"), (-1.0, "rev")):
        for om in (-1.0, 0.0, 1.0):
            out.append((f"const-{tag}{om:+.0f}", hold, np.tile([[v], [om]], (1, n))))
    return out


def detour_guesses(ocp, s0):
    """Paths of states bent around either side of the disc: the base along
    straight lines from s_0's to a point beside the disc (margin m outside it,
    across the straight way to the rest position) and on to the rest position,
    at pace |v| (stopping there), heading along the path (forward) or against
    it (reverse), the inputs those of the path (clipped later). Without a
    disc (the free case) the same paths as with it, so both get the same."""
    n, dt = ocp.n, ocp.dt
    a = np.array(s0[:2], dtype=float)
    cx, cy, r = ocp.obstacle if ocp.obstacle is not None else ocp.detour_obstacle
    way = CO_REST - a
    d = way / np.linalg.norm(way)
    left = np.array([-d[1], d[0]])
    out = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        for margin in (0.1, 0.3):
            corners = [a, np.array([cx, cy]) + sign * (r + margin) * left, CO_REST]
            lengths = [np.linalg.norm(q - p) for p, q in zip(corners, corners[1:])]
            for pace in (1.0, 0.6):
                arc = np.minimum(pace * dt * np.arange(n + 1), sum(lengths))
                pts, dirs = [], []
                for t in arc:
                    k = 0 if t <= lengths[0] else 1
                    t0 = t - (0.0 if k == 0 else lengths[0])
                    e = (corners[k + 1] - corners[k]) / lengths[k]
                    pts.append(corners[k] + t0 * e)
                    dirs.append(math.atan2(e[1], e[0]))
                pts = np.array(pts).T
                for tag, flip, v in (("fwd", 0.0, pace), ("rev", math.pi, -pace)):
                    # Continuous headings, the nearest turn to s_0's, the first s_0's.
                    th = np.unwrap(np.array(dirs) + flip)
                    th += 2 * math.pi * round((s0[2] - th[0]) / (2 * math.pi))
                    th[0] = s0[2]
                    moving = np.diff(arc) > 0
                    gu = np.vstack([np.where(moving, v, 0.0), np.diff(th) / dt])
                    out.append((f"detour-{side}{margin:.1f}-{tag}{pace:.1f}", np.vstack([pts, th]), gu))
    return out


def quadrotor_guesses(ocp, s0, free=None, seed=1212, count=12):
    """The quadrotor's starts: hover (u_ref) with the states held at s_0, or
    at x_ref; straight lines of states from s_0 to x_ref over the horizon and
    over its first half (then held), at u_ref; the states held with no thrust
    and with full thrust; inputs uniform on the bounds (own seed, so that the
    free and the floor OCP get the same), the states held; and, given the free
    optimum (xs, us), it as it is and clipped (each y raised until both rotors
    are on or above the floor)."""
    n = ocp.n
    s0 = np.array(s0, dtype=float)
    hold = np.tile(s0[:, None], (1, n + 1))
    at_ref = np.hstack([s0[:, None], np.tile(ocp.x_ref[:, None], (1, n))])
    hover = np.tile(QU_HOVER[:, None], (1, n))
    t = np.linspace(0.0, 1.0, n + 1)
    line = s0[:, None] + (ocp.x_ref - s0)[:, None] * t
    fast = s0[:, None] + (ocp.x_ref - s0)[:, None] * np.minimum(2 * t, 1.0)
    lo, hi = np.array(ocp.lo)[:, None], np.array(ocp.hi)[:, None]
    out = [("hover-held", hold, hover), ("hover-at-ref", at_ref, hover), ("line", line, hover),
           ("line-fast", fast, hover), ("zero-thrust", hold, np.zeros((2, n))),
           ("full-thrust", hold, np.tile(hi, (1, n)))]
    rng = np.random.default_rng(seed)
    out += [(f"uniform{k:02}", hold, rng.uniform(lo, hi, (ocp.nu, n))) for k in range(count)]
    if free is not None:
        xs, us = free
        clipped = xs.copy()
        clipped[1] = np.maximum(xs[1], QU_ARM * np.abs(np.sin(xs[2])))
        out += [("free", xs, us), ("free-clipped", clipped, us)]
    return [(g, gx, np.clip(gu, lo, hi)) for g, gx, gu in out]


def quadrotor_runs(ocp, s0, free=None):
    """IPOPT from every quadrotor guess: see guessed_runs."""
    return guessed_runs(ocp, s0, quadrotor_guesses(ocp, s0, free))


def guessed_runs(ocp, s0, todo):
    """IPOPT from every guess of `todo` (after one untimed solve): the runs
    for the JSON and the best Solve_Succeeded one (cost, u, x, iterations,
    ms, status, guess), or None."""
    opti, x, u, x0 = build(ocp, True, "ipopt")
    solve(opti, x, u, x0, s0, *todo[0][1:])
    runs, best = [], None
    for gname, gx, gu in todo:
        r = solve(opti, x, u, x0, s0, gx, gu)
        if r is None:
            runs.append({"guess": gname, "failed": True, "status": opti.stats().get("return_status")})
            continue
        cost, us, xs, iters, wall, status = r
        runs.append({"guess": gname, "cost": cost, "iterations": iters, "solve_ms": wall,
                     "status": status})
        if status == "Solve_Succeeded" and (best is None or cost < best[0]):
            best = (*r, gname)
    return runs, best


def quadrotor_case(name, s0, setpoint, n):
    """One quadrotor case: the free OCP first (its optimum seeds two of the
    floor OCP's guesses), then the floor OCP; the best converged run of each,
    checked (the floor's best on or above the floor, g <= 1e-6 at every grid
    state), how many guesses reached the best (within 1e-7 relative), and
    whether the floor is active (the free optimum has a rotor below it)."""
    free_runs, free_best = quadrotor_runs(Quadrotor(n, setpoint, floor=False), s0)
    assert free_best is not None, name
    runs, best = quadrotor_runs(Quadrotor(n, setpoint), s0, free=(free_best[2], free_best[1]))
    assert best is not None, name
    cost, us, xs, iters, wall, status, gname = best
    heights = quadrotor_heights(xs)
    max_g = float(np.max(-heights[:, 1:]))
    assert max_g <= 1e-6, (name, max_g)
    tol = 1e-7 * max(1.0, abs(cost))
    at_best = sum(1 for r in runs if r.get("status") == "Solve_Succeeded" and r["cost"] <= cost + tol)
    free_min = quadrotor_min_height(free_best[2][:, 1:])
    return {
        "name": name, "initial_state": list(map(float, s0)), "setpoint": list(map(float, setpoint)),
        "steps": n, "bounded": True, "solvers": {"ipopt": runs},
        "best_cost": cost, "best_u0": us[:, 0].tolist(), "best_solver": "ipopt", "best_guess": gname,
        "best_x": xs.T.tolist(), "best_u": us.T.tolist(),
        "best_guess_ipopt_ms": wall, "best_iterations": iters,
        "best_max_g": max_g, "best_min_height": float(np.min(heights[:, 1:])),
        # Grid states (1..N) where a rotor is on the floor (within 1e-6).
        "floor_contact": [i for i in range(1, n + 1) if np.min(heights[:, i]) <= 1e-6],
        "guesses_at_best": at_best,
        "free": {"best_cost": free_best[0], "best_u0": free_best[1][:, 0].tolist(),
                 "best_guess": free_best[6], "min_height": free_min,
                 "floor_active": free_min < 0.0, "runs": free_runs},
    }



def car_guesses(ocp, s0, seeds=(), seed=1313, count=6):
    """The car's starts: the states held at s_0 with zero input; straight
    lines of states from s_0 to x_ref over the horizon and over its first
    half (then held), zero input; the states held at constant speed with
    zero input (s_0 rolled forward at v_0, heading psi_0); inputs uniform on
    the bounds (own seed, so that the free and the constrained OCP get the
    same), the states held; and, given optima of relaxed OCPs (seeds: (tag,
    xs, us); the free one, without the lane, without the lateral limit),
    each as it is and clipped into the lane (each y_i to [-1, 1]); all
    clipped to the lane where the OCP has it."""
    n = ocp.n
    s0 = np.array(s0, dtype=float)
    hold = np.tile(s0[:, None], (1, n + 1))
    zero = np.zeros((ocp.nu, n))
    t = np.linspace(0.0, 1.0, n + 1)
    line = s0[:, None] + (ocp.x_ref - s0)[:, None] * t
    fast = s0[:, None] + (ocp.x_ref - s0)[:, None] * np.minimum(2 * t, 1.0)
    tt = ocp.dt * np.arange(n + 1)
    roll = np.vstack([s0[0] + s0[3] * math.cos(s0[2]) * tt, s0[1] + s0[3] * math.sin(s0[2]) * tt,
                      np.full(n + 1, s0[2]), np.full(n + 1, s0[3])])
    lo, hi = np.array(ocp.lo)[:, None], np.array(ocp.hi)[:, None]
    out = [("hold", hold, zero), ("line", line, zero), ("line-fast", fast, zero), ("roll", roll, zero)]
    rng = np.random.default_rng(seed)
    out += [(f"uniform{k:02}", hold, rng.uniform(lo, hi, (ocp.nu, n))) for k in range(count)]
    for tag, xs, us in seeds:
        clipped = xs.copy()
        clipped[1] = np.clip(xs[1], -CA_LANE, CA_LANE)
        out += [(tag, xs, us), (f"{tag}-clipped", clipped, us)]
    out = [(g, gx.copy(), np.clip(gu, lo, hi)) for g, gx, gu in out]
    if ocp.lane:
        for _, gx, _ in out:
            gx[1, 1:] = np.clip(gx[1, 1:], -CA_LANE, CA_LANE)
    return out


def car_runs(ocp, s0, seeds=()):
    """IPOPT from every car guess: see guessed_runs."""
    return guessed_runs(ocp, s0, car_guesses(ocp, s0, seeds))


def car_case(name, s0, setpoint, n):
    """One car case: the free OCP (no lane, no lateral limit), the OCP
    without the lane (the lateral limit kept) and the one without the
    lateral limit (the lane kept), then the OCP with both, seeded also by
    the three relaxed optima; the best converged run of each (a relaxed one
    that fails everywhere, e.g. infeasible, is None), the full one checked
    (the lane and |lateral| <= 2 to 1e-6, the inputs in bounds). Active:
    the lane if the optimum without it leaves the lane, the lateral limit
    if the optimum without it exceeds it; and by the free optimum (leaves
    the lane, free_leaves_lane; exceeds the limit, free_exceeds_lateral).
    Where the constraints bind on the best, and how many guesses reached it
    (within 1e-7 relative)."""
    relaxed = {}
    for tag, lane, lateral in (("free", False, False), ("no-lane", False, True), ("no-lateral", True, False)):
        relaxed[tag] = car_runs(Car(n, setpoint, lane=lane, lateral=lateral), s0)
    assert relaxed["free"][1] is not None, name
    seeds = [(tag, b[2], b[1]) for tag, (_, b) in relaxed.items() if b is not None]
    runs, best = car_runs(Car(n, setpoint), s0, seeds)
    assert best is not None, name
    cost, us, xs, iters, wall, status, gname = best
    max_y = float(np.max(np.abs(xs[1, 1:])))
    lat = car_lateral(xs, us)
    max_lat = float(np.max(np.abs(lat)))
    lo, hi = np.array(CA_BOUNDS[0])[:, None], np.array(CA_BOUNDS[1])[:, None]
    assert max_y <= CA_LANE + 1e-6, (name, max_y)
    assert max_lat <= CA_LAT_MAX + 1e-6, (name, max_lat)
    assert np.all(us >= lo - 1e-9) and np.all(us <= hi + 1e-9), name
    assert abs(xs[:, 0] - np.array(s0)).max() < 1e-9, name
    tol = 1e-7 * max(1.0, abs(cost))
    at_best = sum(1 for r in runs if r.get("status") == "Solve_Succeeded" and r["cost"] <= cost + tol)

    def summary(tag):
        r, b = relaxed[tag]
        if b is None:
            return {"best_cost": None, "runs": r}
        return {"best_cost": b[0], "best_u0": b[1][:, 0].tolist(), "best_guess": b[6],
                "best_iterations": b[3], "max_abs_y": float(np.max(np.abs(b[2][1, 1:]))),
                "max_abs_lateral": float(np.max(np.abs(car_lateral(b[2], b[1])))), "runs": r}

    free, no_lane, no_lateral = summary("free"), summary("no-lane"), summary("no-lateral")
    active = {"lane": no_lane["best_cost"] is not None and no_lane["max_abs_y"] > CA_LANE,
              "lateral": no_lateral["best_cost"] is not None and no_lateral["max_abs_lateral"] > CA_LAT_MAX,
              "free_leaves_lane": free["max_abs_y"] > CA_LANE,
              "free_exceeds_lateral": free["max_abs_lateral"] > CA_LAT_MAX}
    assert active["lane"] or active["lateral"], name
    return {
        "name": name, "initial_state": list(map(float, s0)), "setpoint": list(map(float, setpoint)),
        "x_ref": ocp_x_ref(setpoint), "steps": n, "bounded": True, "solvers": {"ipopt": runs},
        "best_cost": cost, "best_u0": us[:, 0].tolist(), "best_solver": "ipopt", "best_guess": gname,
        "best_x": xs.T.tolist(), "best_u": us.T.tolist(),
        "best_guess_ipopt_ms": wall, "best_iterations": iters,
        "best_max_abs_y": max_y, "best_max_abs_lateral": max_lat,
        # Grid states (1..N) on the lane's edge and stages (0..N-1) at the
        # lateral limit (within 1e-6).
        "lane_contact": [i for i in range(1, n + 1) if abs(xs[1, i]) >= CA_LANE - 1e-6],
        "lateral_contact": [i for i in range(n) if abs(lat[i]) >= CA_LAT_MAX - 1e-6],
        "active": active, "guesses_at_best": at_best,
        "free": free, "no_lane": no_lane, "no_lateral": no_lateral,
    }


def ocp_x_ref(setpoint):
    return [setpoint[0] - CA_LA, setpoint[1], 0.0, 0.0]


def car_main(out_path):
    results = []
    for name, s0, setpoint, n in car_cases():
        case = car_case(name, s0, setpoint, n)
        results.append(case)
        print(f"{name}: best {case['best_cost']:.9f} from {case['best_guess']} "
              f"({case['guesses_at_best']} at it, {case['best_iterations']} it), "
              f"free {case['free']['best_cost']:.9f} max|y| {case['free']['max_abs_y']:.4f} "
              f"max|lat| {case['free']['max_abs_lateral']:.4f}, no-lane {case['no_lane']['best_cost']}, "
              f"no-lateral {case['no_lateral']['best_cost']}; active {case['active']}, "
              f"lane {case['lane_contact']}, lat {case['lateral_contact']}", file=sys.stderr)
    ocp = {"model": "lane_car", "wheelbase": CA_WHEELBASE, "la": CA_LA, "step": CA_DT,
           "steps": CA_N, "q": np.diag(CA_Q).tolist(), "r": np.diag(CA_R).tolist(),
           "terminal": "matrix", "terminal_p": np.diag(CA_P).tolist(),
           "input_min": CA_BOUNDS[0], "input_max": CA_BOUNDS[1], "lane": [-CA_LANE, CA_LANE],
           "lateral_max": CA_LAT_MAX}
    with open(out_path, "w") as f:
        json.dump({"casadi": ca.__version__, "tolerance": 1e-8, "bound_relax_factor": 0.0,
                   "set": "car", "ocp": ocp, "cases": results}, f, indent=1)
        f.write("\n")

def solve(opti, x, u, x0, s0, gx, gu):
    """(cost, u, x, iterations, wall ms of the solve, return status) or None
    on failure."""
    opti.set_value(x0, s0)
    opti.set_initial(x, gx)
    opti.set_initial(u, gu)
    t = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        return None
    wall = 1e3 * (time.perf_counter() - t)
    return (*solved(opti, sol, x, u), wall, opti.stats().get("return_status"))


def solved(opti, sol, x, u):
    return (float(sol.value(opti.f)), np.array(sol.value(u)).reshape(u.shape), np.array(sol.value(x)),
            opti.stats().get("iter_count", -1))


def cases(which):
    """(name, fields for the JSON, the OCP, x0, bounded) of the set `which`."""
    if which == "corridor":
        for name, s0, y_min, y_max, n in corridor_cases():
            # JSON has no infinity: null for a missing wall.
            fields = {"initial_state": s0, "steps": n, "bounded": True,
                      "y_min": None if math.isinf(y_min) else y_min,
                      "y_max": None if math.isinf(y_max) else y_max}
            yield name, fields, Corridor(n, y_min, y_max), s0, True
        return
    if which == "obstacle":
        for name, s0, (cx, cy, r), n in obstacle_cases():
            fields = {"initial_state": s0, "steps": n, "bounded": True,
                      "obstacle": {"cx": cx, "cy": cy, "r": r}}
            yield name, fields, Obstacle(n, (cx, cy, r)), s0, True
        return
    if which == "rail":
        for name, s0, n in rail_cases():
            fields = {"initial_state": s0, "steps": n, "bounded": True, "p_max": RAIL_PMAX}
            yield name, fields, Rail(n), s0, True
        return
    if which == "cartpole":
        for name, s0, n in cartpole_cases():
            yield name, {"initial_state": s0, "steps": n, "bounded": True}, CartPole(n), s0, True
        return
    for name, p0, th0, n, bounded in CASES if which == "paper" else random_cases():
        fields = {"initial_output": p0, "theta0": th0, "steps": n, "bounded": bounded}
        yield name, fields, Unicycle(n), from_output(p0, th0), bounded


def rail_best(case, best):
    """The rail's best trajectory (p on the grid, F), for a test to compare
    with, and IPOPT's time from the guess that found it (the same guess for
    both solvers but for random0 and random1, drawn anew for each; IPOPT from
    it may end in another local optimum)."""
    case["best_p"], case["best_u"] = best[4][0].tolist(), best[5][0].tolist()
    case["best_guess_ipopt_ms"] = best_guess_ipopt_ms(case, best)


def corridor_best(case, best):
    """The corridor's best trajectory (the states s_0 .. s_N, the inputs
    u_0 .. u_{N-1}, one list each) and IPOPT's time from its guess, as on
    the rail."""
    case["best_x"], case["best_u"] = best[4].T.tolist(), best[5].T.tolist()
    case["best_guess_ipopt_ms"] = best_guess_ipopt_ms(case, best)


def obstacle_best(case, ocp, best, rng):
    """The corridor's fields, and the checks: the best converged (IPOPT's
    Solve_Succeeded) and outside the disc (g(s_i) <= 1e-6, i = 1..N); how many
    guesses reached it; and the case without the disc, from the same guesses
    (random0 and random1 drawn anew; the disc is active where the free
    optimum enters it)."""
    corridor_best(case, best)
    g = obstacle_g(ocp.obstacle, best[4])
    case["best_max_g"] = g
    assert g <= 1e-6, (case["name"], g)
    assert best[6] == "Solve_Succeeded", (case["name"], best[6])
    tol = 1e-7 * max(1.0, abs(best[0]))
    case["guesses_at_best"] = sum(1 for runs in case["solvers"].values() for r in runs
                                  if r.get("status") == "Solve_Succeeded" and r["cost"] <= best[0] + tol)
    free = Obstacle(ocp.n, None)
    free.detour_obstacle = ocp.obstacle
    opti, x, u, x0 = build(free, True, "ipopt")
    s0 = case["initial_state"]
    free_best = None
    for _, gx, gu in guesses(free, s0, rng):
        r = solve(opti, x, u, x0, s0, gx, gu)
        if r is not None and r[5] == "Solve_Succeeded" and (free_best is None or r[0] < free_best[0]):
            free_best = r
    case["free"] = {"best_cost": free_best[0], "max_g": obstacle_g(ocp.obstacle, free_best[2])}


def obstacle_g(obstacle, xs):
    """The largest g(s_i), i = 1..N, on the states xs (nx by N + 1)."""
    cx, cy, r = obstacle
    return float(np.max(r * r - (xs[0, 1:] - cx) ** 2 - (xs[1, 1:] - cy) ** 2))


def best_guess_ipopt_ms(case, best):
    runs = [r for r in case["solvers"]["ipopt"] if r["guess"] == best[3] and not r.get("failed")]
    return runs[0]["solve_ms"] if runs else None


def quadrotor_main(out_path):
    results = []
    for name, s0, setpoint, n in quadrotor_cases():
        case = quadrotor_case(name, s0, setpoint, n)
        results.append(case)
        print(f"{name}: best {case['best_cost']:.9f} from {case['best_guess']} "
              f"({case['guesses_at_best']} at it), u0 {case['best_u0']}, "
              f"free {case['free']['best_cost']:.9f} with min height {case['free']['min_height']:.4f}",
              file=sys.stderr)
    ocp = {"mass": QU_MASS, "inertia": QU_INERTIA, "arm": QU_ARM, "gravity": QU_GRAVITY,
           "step": QU_DT, "steps": QU_N, "q": np.diag(QU_Q).tolist(), "r": np.diag(QU_R).tolist(),
           "input_min": QU_BOUNDS[0], "input_max": QU_BOUNDS[1], "terminal_p": QU_P.tolist()}
    with open(out_path, "w") as f:
        json.dump({"casadi": ca.__version__, "tolerance": 1e-8, "bound_relax_factor": 0.0,
                   "set": "quadrotor", "ocp": ocp, "cases": results}, f, indent=1)
        f.write("\n")


def main():
    out_path = sys.argv[1]
    with_times = "--times" in sys.argv
    which = sys.argv[sys.argv.index("--set") + 1] if "--set" in sys.argv else "paper"
    if which == "quadrotor":
        return quadrotor_main(out_path)
    if which == "car":
        return car_main(out_path)
    rng = np.random.default_rng(3)
    results = []
    for name, fields, ocp, s0, bounded in cases(which):
        n = ocp.n
        case = {"name": name, **fields, "solvers": {}}
        best = None
        # Around an obstacle, IPOPT only.
        for solver in ("ipopt",) if which == "obstacle" else ("ipopt", "fatrop"):
            opti, x, u, x0 = build(ocp, bounded, solver)
            # One solve first, so that the times below exclude CasADi's
            # one-off set-up (expansion to SX, code generation).
            solve(opti, x, u, x0, s0, *guesses(ocp, s0, rng)[0][1:])
            runs = []
            for gname, gx, gu in guesses(ocp, s0, rng):
                r = solve(opti, x, u, x0, s0, gx, gu)
                if r is None:
                    runs.append({"guess": gname, "failed": True})
                    if which == "obstacle":
                        runs[-1]["status"] = opti.stats().get("return_status")
                    continue
                cost, us, xs, iters, wall, status = r
                runs.append({"guess": gname, "cost": cost, "iterations": iters, "solve_ms": wall})
                if which == "obstacle":
                    # Only a run to IPOPT's own tolerance counts.
                    runs[-1]["status"] = status
                    if status != "Solve_Succeeded":
                        continue
                if best is None or cost < best[0]:
                    best = (cost, us[:, 0].tolist(), solver, gname, xs, us, status)
            case["solvers"][solver] = runs
            if with_times and which == "paper" and best is not None:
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
        if which == "rail":
            rail_best(case, best)
        elif which == "corridor":
            corridor_best(case, best)
        elif which == "obstacle":
            obstacle_best(case, ocp, best, rng)
        results.append(case)
        print(f"{name}: best {best[0]:.6f} by {best[2]} from {best[3]}, u0 {best[1]}", file=sys.stderr)
    with open(out_path, "w") as f:
        json.dump({"casadi": ca.__version__, "tolerance": 1e-8, "set": which, "cases": results}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
