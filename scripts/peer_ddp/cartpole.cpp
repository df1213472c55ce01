// Peer solvers on rhcd's cart-pole swing-up OCP, driven from C++: Crocoddyl's
// SolverBoxFDDP and mim-solvers' SolverCSQP. scripts/peer_ddp.sh installs them
// (pinned), compiles this file and runs it.
//
// The OCP, written here from its definition (as scripts/peer_nmpc.py and
// scripts/peer_cartpole.py write it; the dynamics of src/model/cartpole.rs):
//   x = (p, theta, v, omega), theta = 0 upright, u = F, |F| <= 80;
//   N = 40 intervals of dt = 0.02 s, each one classical RK4 step with F held;
//   J = sum_{i<N} dt (x_i' Q x_i + R u_i^2) + x_N' P x_N,
//   Q = P = diag(1e3, 1e3, 1e-2, 1e-2), R = 1e-2 (no factor 1/2).
// Derivatives are analytic: the continuous Jacobians pushed through the four
// RK4 stages by the chain rule, i.e. the exact Jacobians of the discrete map
// (checked against central differences below). Lxx, Luu come from the cost
// only (Gauss-Newton, which is what Crocoddyl's solvers use; the cost being
// quadratic, they are its exact Hessians).
//
//   cartpole [NOTE] < CASES > OUT.json
// CASES: one line per case, "name p theta v omega reference_cost". NOTE is
// copied into the JSON (the compile command). Writes compact JSON to stdout.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <crocoddyl/config.hpp>
#include <crocoddyl/core/action-base.hpp>
#include <crocoddyl/core/optctrl/shooting.hpp>
#include <crocoddyl/core/solvers/box-fddp.hpp>
#include <crocoddyl/core/states/euclidean.hpp>
#include <mim_solvers/config.hpp>
#include <mim_solvers/csqp.hpp>

namespace {

using V4 = Eigen::Vector4d;
using M4 = Eigen::Matrix4d;
using Eigen::VectorXd;
using Traj = std::vector<VectorXd>;

constexpr double kCartMass = 1.0, kPoleMass = 0.1, kLength = 0.8, kGravity = 9.81;
constexpr double kDt = 0.02, kFMax = 80.0, kR = 1e-2;
constexpr int kN = 40;
const V4 kQ(1e3, 1e3, 1e-2, 1e-2);  // diagonal of Q, and of P = Q

constexpr int kRepeats = 21;             // cold solves per case, each with a fresh solver
constexpr std::size_t kColdMaxIter = 500;
constexpr std::size_t kWarmMaxIter = 100;
constexpr int kLoopSteps = 100;          // closed loop: 100 sampling periods of h = dt
constexpr double kPlantStep = 0.001;     // the plant: RK4 at 1 ms, F held over h
constexpr double kKktTol = 1e-4;         // rhcd's "converged" (src/ocp/kkt.rs)

// The continuous dynamics f(x, F); with a, b also A = df/dx and B = df/dF.
V4 ode(const V4& x, double force, M4* a = nullptr, V4* b = nullptr) {
  const double M = kCartMass, m = kPoleMass, l = kLength, g = kGravity;
  const double th = x[1], v = x[2], om = x[3];
  const double s = std::sin(th), c = std::cos(th);
  const double d = M + m - m * c * c;
  const double np = -m * l * s * om * om + m * g * c * s + force;      // p'' = np / d
  const double nt = -m * l * c * s * om * om + force * c + (M + m) * g * s;  // th'' = nt / (l d)
  if (a) {
    const double d_th = 2 * m * c * s;
    const double np_th = -m * l * c * om * om + m * g * (c * c - s * s);
    const double nt_th = -m * l * (c * c - s * s) * om * om - force * s + (M + m) * g * c;
    a->setZero();
    (*a)(0, 2) = 1;
    (*a)(1, 3) = 1;
    (*a)(2, 1) = (np_th * d - np * d_th) / (d * d);
    (*a)(2, 3) = -2 * m * l * s * om / d;
    (*a)(3, 1) = (nt_th * d - nt * d_th) / (l * d * d);
    (*a)(3, 3) = -2 * m * l * c * s * om / (l * d);
    *b = V4(0, 0, 1 / d, c / (l * d));
  }
  return V4(v, om, np / d, nt / (l * d));
}

// One classical RK4 step of length h with F held; with fx, fu also the
// Jacobians of this discrete map (each stage's through the ones before it).
V4 rk4(const V4& x, double u, double h, M4* fx = nullptr, V4* fu = nullptr) {
  if (!fx) {
    const V4 k1 = ode(x, u), k2 = ode(x + h / 2 * k1, u);
    const V4 k3 = ode(x + h / 2 * k2, u), k4 = ode(x + h * k3, u);
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const M4 id = M4::Identity();
  M4 a;
  V4 b;
  const V4 k1 = ode(x, u, &a, &b);
  const M4 j1x = a;
  const V4 j1u = b;
  const V4 k2 = ode(x + h / 2 * k1, u, &a, &b);
  const M4 j2x = a * (id + h / 2 * j1x);
  const V4 j2u = a * (h / 2 * j1u) + b;
  const V4 k3 = ode(x + h / 2 * k2, u, &a, &b);
  const M4 j3x = a * (id + h / 2 * j2x);
  const V4 j3u = a * (h / 2 * j2u) + b;
  const V4 k4 = ode(x + h * k3, u, &a, &b);
  const M4 j4x = a * (id + h * j3x);
  const V4 j4u = a * (h * j3u) + b;
  *fx = id + h / 6 * (j1x + 2 * j2x + 2 * j3x + j4x);
  *fu = h / 6 * (j1u + 2 * j2u + 2 * j3u + j4u);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

double stage_cost(const V4& x, double u) { return kDt * (x.dot(kQ.cwiseProduct(x)) + kR * u * u); }
double terminal_cost(const V4& x) { return x.dot(kQ.cwiseProduct(x)); }

// How a running node carries |F| <= 80: BoxFDDP reads the model's control
// limits, CSQP reads inequality constraints g = u in [g_lb, g_ub].
enum class Bound { kNone, kControlLimits, kInequality };

class CartPoleAction : public crocoddyl::ActionModelAbstract {
 public:
  explicit CartPoleAction(Bound bound)
      : crocoddyl::ActionModelAbstract(std::make_shared<crocoddyl::StateVector>(4), 1, 0,
                                       bound == Bound::kInequality ? 1 : 0) {
    const VectorXd lo = VectorXd::Constant(1, -kFMax), hi = VectorXd::Constant(1, kFMax);
    if (bound == Bound::kControlLimits) {
      set_u_lb(lo);
      set_u_ub(hi);
    } else if (bound == Bound::kInequality) {
      set_g_lb(lo);
      set_g_ub(hi);
    }
  }

  // A running node: the RK4 step and dt (x'Qx + R u^2).
  void calc(const std::shared_ptr<crocoddyl::ActionDataAbstract>& d, const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) override {
    const V4 xv = x;
    d->xnext = rk4(xv, u[0], kDt);
    d->cost = stage_cost(xv, u[0]);
    if (get_ng() > 0) d->g[0] = u[0];
  }
  // The terminal node (the solvers call this overload only there): x'Px.
  void calc(const std::shared_ptr<crocoddyl::ActionDataAbstract>& d,
            const Eigen::Ref<const VectorXd>& x) override {
    d->xnext = x;
    d->cost = terminal_cost(V4(x));
  }
  // The step is recomputed rather than cached from calc: four extra
  // evaluations of f, a small share of the Jacobians' cost.
  void calcDiff(const std::shared_ptr<crocoddyl::ActionDataAbstract>& d, const Eigen::Ref<const VectorXd>& x,
                const Eigen::Ref<const VectorXd>& u) override {
    ++linearizations;
    const V4 xv = x;
    M4 fx;
    V4 fu;
    rk4(xv, u[0], kDt, &fx, &fu);
    d->Fx = fx;
    d->Fu = fu;
    d->Lx = 2 * kDt * kQ.cwiseProduct(xv);
    d->Lu[0] = 2 * kDt * kR * u[0];
    d->Lxx = (2 * kDt * kQ).asDiagonal();
    d->Luu(0, 0) = 2 * kDt * kR;
    d->Lxu.setZero();
    if (get_ng() > 0) {
      d->Gx.setZero();
      d->Gu(0, 0) = 1;
    }
  }
  void calcDiff(const std::shared_ptr<crocoddyl::ActionDataAbstract>& d,
                const Eigen::Ref<const VectorXd>& x) override {
    d->Lx = 2 * kQ.cwiseProduct(V4(x));
    d->Lxx = (2 * kQ).asDiagonal();
  }

  // Crocoddyl 3's scalar casting asks for these; only double is used here.
  std::shared_ptr<crocoddyl::ActionModelBase> cloneAsDouble() const override {
    return std::make_shared<CartPoleAction>(*this);
  }
  std::shared_ptr<crocoddyl::ActionModelBase> cloneAsFloat() const override {
    throw std::logic_error("CartPoleAction is double only");
  }

  std::size_t linearizations = 0;  // calls of the running calcDiff (N per linearization)
};

struct Config {
  std::string name;
  bool csqp;
  double tol;  // BoxFDDP's th_stop, CSQP's termination tolerance; NaN: the solver's default
};

// One solver on a fresh problem: all N running nodes share one model (each
// has its own data), as Crocoddyl's examples do.
struct Peer {
  std::shared_ptr<CartPoleAction> stage;
  std::shared_ptr<crocoddyl::ShootingProblem> problem;
  std::shared_ptr<crocoddyl::SolverAbstract> solver;

  Peer(const Config& c, const V4& x0)
      : stage(std::make_shared<CartPoleAction>(c.csqp ? Bound::kInequality : Bound::kControlLimits)) {
    std::vector<std::shared_ptr<crocoddyl::ActionModelAbstract>> running(kN, stage);
    problem = std::make_shared<crocoddyl::ShootingProblem>(VectorXd(x0), running,
                                                           std::make_shared<CartPoleAction>(Bound::kNone));
    problem->set_nthreads(1);  // the wheel is built with OpenMP: time one core, not two busy ones
    if (c.csqp) {
      auto s = std::make_shared<mim_solvers::SolverCSQP>(problem);
      if (!std::isnan(c.tol)) s->set_termination_tolerance(c.tol);
      solver = s;
    } else {
      auto s = std::make_shared<crocoddyl::SolverBoxFDDP>(problem);
      if (!std::isnan(c.tol)) s->set_th_stop(c.tol);
      solver = s;
    }
  }
  double tolerance() const {
    if (auto s = std::dynamic_pointer_cast<mim_solvers::SolverCSQP>(solver)) return s->get_termination_tolerance();
    return solver->get_th_stop();
  }
  // The value the solver compares with its tolerance: BoxFDDP's expected
  // decrease |d1 + d2/2|, CSQP's KKT residual.
  double criterion() const {
    if (auto s = std::dynamic_pointer_cast<mim_solvers::SolverCSQP>(solver)) return s->get_KKT();
    return solver->get_stop();
  }
};

struct Outcome {
  bool converged;
  std::size_t iter;            // the solver's own count (get_iter)
  std::size_t linearizations;  // derivative evaluations of the whole trajectory
  double ms, criterion;
  Traj xs, us;
};

Outcome run(Peer& p, const Traj& xs, const Traj& us, std::size_t maxiter) {
  const std::size_t before = p.stage->linearizations;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = p.solver->solve(xs, us, maxiter, false, std::numeric_limits<double>::quiet_NaN());
  const auto t1 = std::chrono::steady_clock::now();
  return {ok, p.solver->get_iter(), (p.stage->linearizations - before) / kN,
          std::chrono::duration<double, std::milli>(t1 - t0).count(), p.criterion(), p.solver->get_xs(),
          p.solver->get_us()};
}

// The KKT residuals as rhcd measures them (src/ocp/kkt.rs): costates along
// (x, u), lambda_N = grad phi(x_N), lambda_i = l_x + Fx' lambda_{i+1}; the
// input gradient g_i = l_u + Fu' lambda_{i+1}; on a bound (within 1e-9
// (1 + |u|)) only its wrong-signed part counts; complementarity is
// g+ (u - lo) and g- (hi - u) (so an interior input's |g| times its distance
// to a bound, up to 160 |g|), plus any violation; the defect includes x_0 - x0.
struct Kkt {
  double stationarity = 0, defect = 0, complementarity = 0;
  double max() const { return std::max({stationarity, defect, complementarity}); }
};

Kkt kkt(const V4& x0, const Traj& xs, const Traj& us) {
  Kkt r;
  r.defect = (V4(xs[0]) - x0).cwiseAbs().maxCoeff();
  V4 lambda = 2 * kQ.cwiseProduct(V4(xs[kN]));
  for (int i = kN - 1; i >= 0; --i) {
    const V4 x = xs[i];
    const double u = us[i][0];
    M4 fx;
    V4 fu;
    const V4 next = rk4(x, u, kDt, &fx, &fu);
    r.defect = std::max(r.defect, (V4(xs[i + 1]) - next).cwiseAbs().maxCoeff());
    const double g = 2 * kDt * kR * u + fu.dot(lambda);
    const double tol = 1e-9 * (1 + std::abs(u));
    const double st = u <= -kFMax + tol ? std::max(-g, 0.0) : u >= kFMax - tol ? std::max(g, 0.0) : std::abs(g);
    const double comp = std::max({std::max(g, 0.0) * std::max(u + kFMax, 0.0),
                                  std::max(-g, 0.0) * std::max(kFMax - u, 0.0), std::abs(u) - kFMax});
    r.stationarity = std::max(r.stationarity, st);
    r.complementarity = std::max(r.complementarity, comp);
    lambda = 2 * kDt * kQ.cwiseProduct(x) + fx.transpose() * lambda;
  }
  return r;
}

// J of the inputs: the states rolled out from x0 (what IPOPT's cost is).
double rollout_cost(const V4& x0, const Traj& us) {
  V4 x = x0;
  double j = 0;
  for (int i = 0; i < kN; ++i) {
    j += stage_cost(x, us[i][0]);
    x = rk4(x, us[i][0], kDt);
  }
  return j + terminal_cost(x);
}

// --- JSON, compact (peer_ddp.sh pretty-prints it) ---
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string str(const std::string& s) {
  std::string q = "\"";
  for (char ch : s) q += ch == '"' || ch == '\\' ? std::string("\\") + ch : std::string(1, ch);
  return q + "\"";
}
std::string arr(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + num(v[i]);
  return s + "]";
}
class Obj {
  std::string s_;

 public:
  Obj& add(const std::string& key, const std::string& raw) {
    s_ += (s_.empty() ? "" : ",") + str(key) + ":" + raw;
    return *this;
  }
  Obj& add(const std::string& key, double v) { return add(key, num(v)); }
  Obj& add(const std::string& key, bool v) { return add(key, std::string(v ? "true" : "false")); }
  Obj& add(const std::string& key, int v) { return add(key, std::to_string(v)); }
  Obj& add(const std::string& key, std::size_t v) { return add(key, std::to_string(v)); }
  Obj& add(const std::string& key, const char* v) { return add(key, str(v)); }
  std::string json() const { return "{" + s_ + "}"; }
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::string kkt_json(const Kkt& k) {
  return Obj().add("stationarity", k.stationarity).add("defect", k.defect).add("complementarity", k.complementarity).json();
}

// Central differences of the RK4 map against its analytic Jacobians at the
// cases' initial states with a few forces.
double derivative_check(const std::vector<V4>& states) {
  double worst = 0;
  for (const V4& x : states) {
    for (double u : {-80.0, -3.0, 0.0, 41.5}) {
      M4 fx;
      V4 fu;
      rk4(x, u, kDt, &fx, &fu);
      const double e = 1e-6;
      for (int j = 0; j < 5; ++j) {
        V4 xp = x, xm = x;
        double up = u, um = u;
        if (j < 4) {
          xp[j] += e;
          xm[j] -= e;
        } else {
          up += e;
          um -= e;
        }
        const V4 col = (rk4(xp, up, kDt) - rk4(xm, um, kDt)) / (2 * e);
        const V4 an = j < 4 ? V4(fx.col(j)) : fu;
        worst = std::max(worst, ((col - an).array().abs() / (1 + an.array().abs())).maxCoeff());
      }
    }
  }
  return worst;
}

struct Case {
  std::string name;
  V4 x0;
  double reference;
};

// Cold solves of one case from one guess: kRepeats fresh solvers, the median
// time; the iterations at which rhcd's KKT test first passes (re-solving with
// maxiter = 1, 2, ..., each iteration count a fresh solver).
std::string cold(const Config& c, const Case& k, const std::string& guess, Outcome* out) {
  Traj gx, gu;  // "crocoddyl_default": empty, i.e. xs at the origin (x_0 the problem's), us zero
  if (guess == "hold") {
    gx.assign(kN + 1, VectorXd(k.x0));
    gu.assign(kN, VectorXd::Zero(1));
  }
  std::vector<double> times;
  Outcome o{};
  for (int r = 0; r < kRepeats; ++r) {
    Peer p(c, k.x0);
    o = run(p, gx, gu, kColdMaxIter);
    times.push_back(o.ms);
  }
  // Stationarity (with the defect, else the costates mean nothing) and all
  // three residuals; searched only when the final iterate meets them.
  const Kkt final_kkt = kkt(k.x0, o.xs, o.us);
  auto stationary = [](const Kkt& r) { return std::max(r.stationarity, r.defect) <= kKktTol; };
  std::string first_stat = "null", first_kkt = "null";
  bool want_stat = stationary(final_kkt), want_kkt = final_kkt.max() <= kKktTol;
  for (std::size_t m = 1; m <= kColdMaxIter && (want_stat || want_kkt); ++m) {
    Peer p(c, k.x0);
    const Outcome q = run(p, gx, gu, m);
    const Kkt r = kkt(k.x0, q.xs, q.us);
    if (want_stat && stationary(r)) {
      first_stat = std::to_string(m);
      want_stat = false;
    }
    if (want_kkt && r.max() <= kKktTol) {
      first_kkt = std::to_string(m);
      want_kkt = false;
    }
  }
  const double cost = rollout_cost(k.x0, o.us);
  const double rel = (cost - k.reference) / k.reference;
  if (out) *out = o;
  return Obj()
      .add("guess", str(guess))
      .add("converged", o.converged)
      .add("iter", o.iter)
      .add("linearizations", o.linearizations)
      .add("maxiter_to_stationarity_1e-4", first_stat)
      .add("maxiter_to_kkt_1e-4", first_kkt)
      .add("criterion", o.criterion)
      .add("kkt", kkt_json(final_kkt))
      .add("cost", cost)
      .add("rel_diff_vs_reference", rel)
      .add("same_optimum", std::abs(rel) <= 1e-3)
      .add("u0", o.us[0][0])
      .add("solve_ms_median", percentile(times, 0.5))
      .add("solve_ms_min", percentile(times, 0.0))
      .add("solve_ms_max", percentile(times, 1.0))
      .json();
}

V4 plant(V4 x, double u) {
  for (int i = 0; i < 20; ++i) x = rk4(x, u, kPlantStep);
  return x;
}

// The closed loop from x0: at each sample one warm solve from the current
// state, u_0* applied at once for h; the first guess is the cold optimum,
// then the previous solution shifted one interval (last state repeated,
// last input held), its first state replaced by the current one.
std::string closed_loop(const Config& c, const V4& x0, const Outcome& optimum) {
  Peer p(c, x0);
  Traj gx = optimum.xs, gu = optimum.us;
  V4 x = x0;
  std::vector<double> times, iters, lins, thetas{x0[1]};
  int converged = 0, kkt_ok = 0;
  std::string unconverged = "[";  // the steps whose solve returned false
  double cost = 0;
  for (int k = 0; k < kLoopSteps; ++k) {
    p.problem->set_x0(VectorXd(x));
    gx[0] = x;
    const Outcome o = run(p, gx, gu, kWarmMaxIter);
    times.push_back(o.ms);
    iters.push_back(static_cast<double>(o.iter));
    lins.push_back(static_cast<double>(o.linearizations));
    converged += o.converged;
    if (!o.converged) {
      unconverged += (unconverged.size() > 1 ? "," : "") +
                     Obj().add("step", k).add("iter", o.iter).add("criterion", o.criterion).json();
    }
    kkt_ok += kkt(x, o.xs, o.us).max() <= kKktTol;
    const double u = std::clamp(o.us[0][0], -kFMax, kFMax);  // CSQP's ADMM may leave it a hair outside
    cost += stage_cost(x, u);
    x = plant(x, u);
    thetas.push_back(x[1]);
    gx.assign(o.xs.begin() + 1, o.xs.end());
    gx.push_back(o.xs.back());
    gu.assign(o.us.begin() + 1, o.us.end());
    gu.push_back(o.us.back());
  }
  cost += terminal_cost(x);
  double held = 0;  // max |theta| over the last 0.5 s (samples 75..100)
  for (std::size_t i = thetas.size() - 26; i < thetas.size(); ++i) held = std::max(held, std::abs(thetas[i]));
  return Obj()
      .add("steps", kLoopSteps)
      .add("maxiter", kWarmMaxIter)
      .add("converged_steps", converged)
      .add("kkt_1e-4_steps", kkt_ok)
      .add("unconverged", unconverged + "]")
      .add("iter_median", percentile(iters, 0.5))
      .add("iter_max", percentile(iters, 1.0))
      .add("linearizations_median", percentile(lins, 0.5))
      .add("linearizations_max", percentile(lins, 1.0))
      .add("solve_ms_median", percentile(times, 0.5))
      .add("solve_ms_p99", percentile(times, 0.99))
      .add("solve_ms_max", percentile(times, 1.0))
      .add("cost", cost)
      .add("max_abs_theta_last_0_5_s", held)
      .add("swung_up_and_held", held < 0.1)
      .add("final_state", arr({x[0], x[1], x[2], x[3]}))
      .json();
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  f >> a >> b >> c;
  return arr({a, b, c});
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Case> cases;
  Case k;
  while (std::cin >> k.name >> k.x0[0] >> k.x0[1] >> k.x0[2] >> k.x0[3] >> k.reference) cases.push_back(k);
  if (cases.empty()) {
    std::cerr << "no cases on stdin (lines: name p theta v omega reference_cost)\n";
    return 1;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // BoxFDDP at SolverAbstract's default th_stop (1e-9) and at BoxFDDP's own
  // (its constructor overrides it); CSQP at its own and at rhcd's 1e-4.
  const std::vector<Config> configs = {
      {"boxfddp_th_stop_1e-9", false, 1e-9},
      {"boxfddp_default", false, nan},
      {"csqp_default", true, nan},
      {"csqp_tol_1e-4", true, 1e-4}};  // rhcd's converged threshold: the default is not reached here

  Obj solvers;
  for (const Config& c : configs) {
    Peer p(c, cases[0].x0);
    Obj s;
    s.add("tolerance", p.tolerance()).add("threads", p.problem->get_nthreads());
    if (auto q = std::dynamic_pointer_cast<mim_solvers::SolverCSQP>(p.solver)) {
      s.add("eps_abs", q->get_eps_abs())
          .add("eps_rel", q->get_eps_rel())
          .add("max_qp_iters", q->get_max_qp_iters())
          .add("filter_line_search", q->get_use_filter_line_search());
    }
    solvers.add(c.name, s.json());
  }

  const std::string load_before = loadavg();
  std::string case_list = "[", loop;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Obj runs;
    for (const Config& c : configs) {
      Outcome hold;
      const std::string a = cold(c, cases[i], "hold", &hold);
      const std::string b = cold(c, cases[i], "crocoddyl_default", nullptr);
      runs.add(c.name, "[" + a + "," + b + "]");
      if (i == 0) loop += (loop.empty() ? "" : ",") + str(c.name) + ":" + closed_loop(c, cases[0].x0, hold);
    }
    case_list += (i ? "," : "") + Obj()
                                      .add("name", str(cases[i].name))
                                      .add("initial_state", arr({cases[i].x0[0], cases[i].x0[1], cases[i].x0[2], cases[i].x0[3]}))
                                      .add("reference_cost", cases[i].reference)
                                      .add("solvers", runs.json())
                                      .json();
    std::cerr << cases[i].name << " done\n";
  }
  case_list += "]";

  std::vector<V4> states;
  for (const Case& c : cases) states.push_back(c.x0);
  std::cout << Obj()
                   .add("crocoddyl", CROCODDYL_VERSION)
                   .add("mim_solvers", MIM_SOLVERS_VERSION)
                   .add("compiler", "g++ " __VERSION__)
                   .add("compiled_with", str(argc > 1 ? argv[1] : ""))
                   .add("load_average_1_5_15_min_before", load_before)
                   .add("load_average_1_5_15_min_after", loadavg())
                   .add("problem",
                        Obj()
                            .add("N", kN)
                            .add("interval", kDt)
                            .add("discretization", "one classical RK4 step per interval, F held")
                            .add("cost", "J = sum_{i<N} interval (x_i' Q x_i + u_i' R u_i) + x_N' P x_N")
                            .add("Q", arr({kQ[0], kQ[1], kQ[2], kQ[3]}))
                            .add("R", arr({kR}))
                            .add("P", arr({kQ[0], kQ[1], kQ[2], kQ[3]}))
                            .add("F_max", kFMax)
                            .add("derivatives", "analytic Jacobians of the RK4 map; Gauss-Newton (cost Hessians only)")
                            .add("derivative_check_max_rel_error", derivative_check(states))
                            .json())
                   .add("settings",
                        Obj()
                            .add("repeats", kRepeats)
                            .add("cold_maxiter", kColdMaxIter)
                            .add("guesses", "hold: xs all x0, us zero; crocoddyl_default: no guess passed, "
                                            "i.e. xs zero (the origin) but x_0 = x0, us zero")
                            .add("times", "ms, steady_clock around solve() only; the solver and problem built "
                                          "fresh before each cold solve")
                            .add("iter", "the solver's get_iter(): BoxFDDP returns at loop index iter after "
                                         "iter + 1 steps, CSQP tests its KKT before its step (iter steps taken)")
                            .add("linearizations", "calcDiff sweeps over the trajectory")
                            .add("maxiter_to_stationarity_1e-4",
                                 "smallest maxiter whose iterate has max |dH/du| (costates; on a bound its "
                                 "wrong-signed part) and the dynamics defect <= 1e-4")
                            .add("maxiter_to_kkt_1e-4",
                                 "smallest maxiter whose iterate has rhcd's KKT residuals (src/ocp/kkt.rs) <= 1e-4")
                            .add("criterion", "BoxFDDP: stop = |d1 + d2/2| (expected decrease); CSQP: its KKT")
                            .add("solvers", solvers.json())
                            .json())
                   .add("cases", case_list)
                   .add("closed_loop", "{" + loop + "}")
                   .json()
            << "\n";
  return 0;
}
