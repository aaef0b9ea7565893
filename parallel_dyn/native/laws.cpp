// Control laws in C++ for the compiled closed loop: PD (parallel_dyn.controllers.pd.PD) and
// the L1 adaptive law (parallel_dyn.controllers.l1, spec 01 eqs 47-61).
//
// The Python classes remain the definitions: these are the same sequences of operations on the same
// state, which stays in the controller's numpy arrays (updated in place), so signals, reset and
// logging work unchanged. They exist because a law is a few to forty numpy calls on short vectors
// per period, as costly as a 24-closure-row robot's constrained dynamics at 10 kHz. Matrix products
// are summed in index order, so results equal numpy's (BLAS) to rounding, not bitwise. The table that
// binds a controller class to its law here is parallel_dyn/native/laws.py.
#include "buffers.hpp"  // first: it includes Python.h
#include "law.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace parallel_dyn {
namespace {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Matrix read_matrix(const bp::object& obj, Eigen::Index rows, Eigen::Index cols, const char* what) {
  Buffer b(obj, rows * cols, what, false);
  return Eigen::Map<Matrix>(b.map().data(), rows, cols);
}

// theta += gain_dt Proj(theta, y), then back onto the bound (filters.proj_update).
void proj_update_norm(Map theta, const Vector& y, double gain_dt, double tmax, double eps, Vector& p) {
  const double tmax2 = tmax * tmax, nt2 = theta.dot(theta);
  const double f = ((eps + 1.0) * nt2 - tmax2) / (eps * tmax2);
  p = y;
  if (f > 0.0) {
    const double ty = theta.dot(y);
    if (ty > 0.0) p -= (f * ty / nt2) * theta;
  }
  theta += gain_dt * p;
  const double nt = std::sqrt(theta.dot(theta));
  if (nt > tmax) theta *= tmax / nt;
}

void proj_update_box(Map theta, const Vector& y, double gain_dt, const Vector& tmax, double eps, Vector& p) {
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double tmax2 = tmax[i] * tmax[i];
    const double f = ((eps + 1.0) * theta[i] * theta[i] - tmax2) / (eps * tmax2);
    p[i] = (f > 0.0 && theta[i] * y[i] > 0.0) ? y[i] * (1.0 - f) : y[i];
  }
  theta += gain_dt * p;
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta[i] = std::min(std::max(theta[i], -tmax[i]), tmax[i]);
}

// tau = Kp (qa_d - qa) + Kd (va_d - va)
class PDLaw : public Law {
 public:
  PDLaw(bp::object Kp, bp::object Kd, Eigen::Index n)
      : n_(n), Kp_(read_matrix(Kp, n, n, "Kp")), Kd_(read_matrix(Kd, n, n, "Kd")), e_(n), ed_(n), tau_(n) {}
  Eigen::Index n() const override { return n_; }
  const double* compute(double, const double* qa, const double* va, const double* qd, const double* vd,
                        const double*, const double*) override {
    using CMap = Eigen::Map<const Vector>;
    e_ = CMap(qd, n_) - CMap(qa, n_);
    ed_ = CMap(vd, n_) - CMap(va, n_);
    tau_ = Kp_ * e_;
    tau_ += Kd_ * ed_;
    return tau_.data();
  }

 private:
  Eigen::Index n_;
  Matrix Kp_, Kd_;
  Vector e_, ed_, tau_;
};

class L1Law : public Law {
 public:
  // a: the controller's arrays by name. Matrices (n x n, row-major): Lambda, A_m, K, P; filter Ad
  // (o x o), Bd, Cd (o). State (written in place): x (o x n, the filter state), theta_hat, sigma_hat,
  // eta_hat, r, r_hat, r_tilde, gamma_ad, tau_ff, tau (n), r_norm (1). theta_max, sigma_max: (1,) for
  // projection "norm", (n,) for "box".
  L1Law(bp::dict a, double Dd, bool box, double gain_dt, double eps, bool running, double dt, bool feedforward)
      : n_(bp::len(a["theta_hat"])), o_(bp::len(a["Bd"])),
        Lambda_(read_matrix(a["Lambda"], n_, n_, "Lambda")), A_m_(read_matrix(a["A_m"], n_, n_, "A_m")),
        K_(read_matrix(a["K"], n_, n_, "K")), P_(read_matrix(a["P"], n_, n_, "P")),
        Ad_(read_matrix(a["Ad"], o_, o_, "Ad")), Bd_(read_matrix(a["Bd"], o_, 1, "Bd")),
        Cd_(read_matrix(a["Cd"], o_, 1, "Cd")), Dd_(Dd),
        x_(a["x"], o_ * n_, "filter state x", true), theta_hat_(a["theta_hat"], n_, "theta_hat", true),
        sigma_hat_(a["sigma_hat"], n_, "sigma_hat", true), eta_hat_(a["eta_hat"], n_, "eta_hat", true),
        r_(a["r"], n_, "r", true), r_hat_(a["r_hat"], n_, "r_hat", true),
        r_tilde_(a["r_tilde"], n_, "r_tilde", true), gamma_ad_(a["gamma_ad"], n_, "gamma_ad", true),
        tau_ff_(a["tau_ff"], n_, "tau_ff", true), tau_(a["tau"], n_, "tau", true),
        r_norm_(a["r_norm"], 1, "r_norm", true),
        theta_max_(read_matrix(a["theta_max"], box ? n_ : 1, 1, "theta_max")),
        sigma_max_(read_matrix(a["sigma_max"], box ? n_ : 1, 1, "sigma_max")),
        box_(box), gain_dt_(gain_dt), eps_(eps), running_(running), dt_(dt), feedforward_(feedforward),
        e_(n_), dr_(n_), Pr_(n_), y_(n_), p_(n_), xn_(o_, n_) {}

  Eigen::Index n() const override { return n_; }
  bool needs_feedforward() const override { return feedforward_; }

  // tau (written in place) for measured qa, va and the reference; tau_ff: None, or the feed-forward
  // of this period (copied into the tau_ff array and added).
  void step(bp::object qa_in, bp::object va_in, bp::object qd_in, bp::object vd_in, bp::object ff_in) {
    // every input is read before any state changes: a refused input leaves the law as it was
    Input qa(qa_in, n_, "qa"), va(va_in, n_, "va"), qd(qd_in, n_, "ref.qa"), vd(vd_in, n_, "ref.va");
    std::optional<Input> ff;
    if (!ff_in.is_none()) ff.emplace(ff_in, n_, "tau_ff");
    compute(0.0, (*qa).data(), (*va).data(), (*qd).data(), (*vd).data(), nullptr, ff ? (**ff).data() : nullptr);
  }

  const double* compute(double, const double* qa_p, const double* va_p, const double* qd_p, const double* vd_p,
                        const double*, const double* ff) override {
    using CMap = Eigen::Map<const Vector>;
    CMap qa(qa_p, n_), va(va_p, n_), qd(qd_p, n_), vd(vd_p, n_);
    Map r = r_.map(), r_hat = r_hat_.map(), r_tilde = r_tilde_.map(), eta = eta_hat_.map();
    Map gamma = gamma_ad_.map(), tau = tau_.map(), theta = theta_hat_.map(), sigma = sigma_hat_.map();
    Eigen::Map<Matrix> x(x_.map().data(), o_, n_);
    e_ = qa - qd;  // r = Lambda (qa - qa_d) + va - va_d   (48)
    r = Lambda_ * e_;
    r += va;
    r -= vd;
    if (first_) {
      r_hat = r;
      first_ = false;
    }
    double& r_norm = r_norm_.map()[0];
    const double rn = r.cwiseAbs().maxCoeff();
    r_norm = running_ ? std::max(r_norm, rn) : rn;
    const double rho = r_norm;
    r_tilde = r_hat - r;
    eta = theta * rho;  // eta_hat = theta_hat ||r_t|| + sigma_hat; Gamma_ad = C(s) eta_hat   (58)
    eta += sigma;
    gamma = x.transpose() * Cd_;
    if (Dd_ != 0.0) gamma += Dd_ * eta;
    xn_ = Ad_ * x;
    x = Bd_ * eta.transpose();
    x += xn_;
    tau = A_m_ * r;  // (61), (72)
    tau += gamma;
    if (feedforward_ && ff) {  // the standard law (72) has none, whatever the reference carries
      Map tau_ff = tau_ff_.map();
      tau_ff = CMap(ff, n_);
      tau += tau_ff;
    }
    dr_ = A_m_ * r_hat;  // predictor, forward Euler   (55)
    dr_ += gamma;
    dr_ -= eta;
    dr_ -= K_ * r_tilde;
    dr_ *= dt_;
    r_hat += dr_;
    Pr_ = P_ * r_tilde;  // adaptation with projection   (56), (57)
    y_ = Pr_ * rho;
    if (box_) {
      proj_update_box(theta, y_, gain_dt_, theta_max_, eps_, p_);
      proj_update_box(sigma, Pr_, gain_dt_, sigma_max_, eps_, p_);
    } else {
      proj_update_norm(theta, y_, gain_dt_, theta_max_[0], eps_, p_);
      proj_update_norm(sigma, Pr_, gain_dt_, sigma_max_[0], eps_, p_);
    }
    return tau.data();
  }

 private:
  Eigen::Index n_, o_;
  Matrix Lambda_, A_m_, K_, P_, Ad_;
  Vector Bd_, Cd_;
  double Dd_;
  Buffer x_, theta_hat_, sigma_hat_, eta_hat_, r_, r_hat_, r_tilde_, gamma_ad_, tau_ff_, tau_, r_norm_;
  Vector theta_max_, sigma_max_;
  bool box_;
  double gain_dt_, eps_;
  bool running_;
  double dt_;
  bool feedforward_;
  bool first_ = true;
  Vector e_, dr_, Pr_, y_, p_;
  Matrix xn_;
};

}  // namespace

void export_laws() {
  bp::class_<Law, boost::noncopyable>("Law", "A control law the compiled closed loop can call.", bp::no_init)
      .add_property("needs_feedforward", &Law::needs_feedforward);
  bp::class_<PDLaw, bp::bases<Law>, boost::noncopyable>(
      "PDLaw", "tau = Kp (qa_d - qa) + Kd (va_d - va) (see parallel_dyn.controllers.pd.PD).",
      bp::init<bp::object, bp::object, Eigen::Index>((bp::arg("Kp"), "Kd", "n")));
  bp::class_<L1Law, bp::bases<Law>, boost::noncopyable>(
      "L1Law", "One period of the L1 adaptive law on the controller's arrays (see parallel_dyn.controllers.l1).",
      bp::init<bp::dict, double, bool, double, double, bool, double, bool>(
          (bp::arg("arrays"), "Dd", "box", "gain_dt", "eps", "running", "dt", "feedforward")))
      .def("step", &L1Law::step, (bp::arg("qa"), "va", "qa_d", "va_d", "tau_ff"));
}

}  // namespace parallel_dyn
