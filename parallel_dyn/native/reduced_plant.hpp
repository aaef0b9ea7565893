// A closed chain as a plant in reduced coordinates, the specialised families (translating_plant.cpp,
// ups_plant.cpp; generic_plant.cpp is the general one): the state is the independent position coordinates X and velocity coordinates
// nu; every other tree joint follows from them (in closed form, or by Gauss-Newton converged to
// round-off), so the closures hold exactly (no Baumgarte term, no projection). A subclass gives, at
// (X, nu), the tree configuration qt, the tree velocity v = W(X) nu and the drift a0 = W_dot nu (the
// tree's acceleration at nu_dot = 0), and adds its bodies' shares to the reduced equations. With
// a = W nu_dot + a0 the closure forces drop out of W^T (M a + b - tau) = 0:
//     A nu_dot = W^T tau - W^T (M a0 + b),   A = W^T M W,
// both sides summed body by body (Kane's form; M and b are never formed): with a body's partial
// velocities Jw (angular) and Jv (of its centre of mass), 3 x n_nu, and its accelerations alpha0, a_c0
// at nu_dot = 0,
//     A = sum m Jv^T Jv + Jw^T I Jw,   W^T (M a0 + b) = sum Jv^T m (a_c0 - g) + Jw^T (I alpha0 + w x I w),
// the inertias read from the caller's Model every step (a payload edited into it is seen), g its
// gravity, tau = S^T sat(tau_a) - friction(v). A family may sum a group of bodies in coordinates of
// its own (a leg's joint rates) and map the group's share through its rows of W, or take a subtree's
// share from crba and rnea (ups_plant.cpp).
// Semi-implicit Euler like the closed-chain plant: nu+ = nu + h nu_dot, then X moves with nu+ (the
// subclass's integrate). simulation/plants/<family>.py reads a robot's layout, checks that it fits and hands it
// over as the family's typed layout (a bound struct, T::Layout); tests
// compare the tree accelerations with constraintDynamics.
#pragma once

#include "buffers.hpp"  // first: it includes Python.h

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/spatial/explog.hpp>

#include "joint_inertia.hpp"
#include "stepper.hpp"

namespace parallel_dyn {
namespace reduced {

using Model = pinocchio::Model;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;
constexpr int MAX_NU = 12;  // velocity coordinates at most: the partials below have a fixed capacity
using Partial = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, MAX_NU>;  // d(velocity)/d(nu), 3 x n_nu

inline std::vector<int> ints(const bp::object& l) {
  std::vector<int> out;
  for (long k = 0; k < bp::len(l); ++k) out.push_back(bp::extract<int>(l[k]));
  return out;
}

// Exactly n numbers of a sequence (a list, a numpy array), copied; `what` names it in the error.
inline std::vector<double> doubles(const bp::object& l, size_t n, const char* what) {
  const size_t len = static_cast<size_t>(bp::len(l));
  if (len != n)
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) + " numbers, got " +
                                std::to_string(len));
  std::vector<double> out(n);
  for (size_t k = 0; k < n; ++k) out[k] = bp::extract<double>(l[k]);
  return out;
}

// The elements of a list of bound structs T, copied; `what` names it in the error.
template <class T>
std::vector<T> items(const bp::list& l, const char* what) {
  std::vector<T> out;
  for (long k = 0; k < bp::len(l); ++k) {
    bp::extract<const T&> e(l[k]);
    if (!e.check()) throw std::invalid_argument(std::string(what) + ": item " + std::to_string(k) + " has the wrong type");
    out.push_back(e());
  }
  return out;
}

inline M3 rows3(const double* p) {
  M3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = p[3 * r + c];
  return R;
}

// The angle nearest `near` among the values `a` + 2 pi k.
inline double unwrap(double a, double near) { return a + 2 * M_PI * std::round((near - a) / (2 * M_PI)); }

// The rotation of a free flyer's configuration x = (p, quaternion x y z w), normalised.
inline M3 free_flyer_rotation(const double* x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix();
}

// A free flyer's configuration x (7) moved for h [s] with world velocity p_dot and angular velocity omega,
// as pinocchio::integrate moves it: M+ = M exp6(h (R^T p_dot, R^T omega)), the quaternion kept on x's
// hemisphere.
inline void integrate_free_flyer(double* x, const V3& p_dot, const V3& omega, double h) {
  const M3 R = free_flyer_rotation(x);
  const pinocchio::SE3 Mn = pinocchio::SE3(R, Eigen::Map<const V3>(x)) *
                            pinocchio::exp6(pinocchio::Motion(h * (R.transpose() * p_dot), h * (R.transpose() * omega)));
  Eigen::Quaterniond qn(Mn.rotation());
  const Eigen::Quaterniond q0(x[6], x[3], x[4], x[5]);
  if (qn.dot(q0) < 0) qn.coeffs() *= -1.0;
  qn.normalize();
  Eigen::Map<V3> p(x);
  Eigen::Map<Eigen::Vector4d> quaternion(x + 3);
  p = Mn.translation();
  quaternion = qn.coeffs();  // x, y, z, w: Pinocchio's order
}

class ReducedPlant : public EffortStepper {
 public:
  ReducedPlant(bp::object model, bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
               bp::list actuated_v, double h, int substeps, int frame_id, double v_max, Eigen::Index n_x,
               Eigen::Index n_nu, const char* reach)
      : EffortStepper(q, v, tau_applied, frame_pose, bp::extract<const Model&>(model)().nq,
                      bp::extract<const Model&>(model)().nv, actuated_v),
        model_obj_(model), m_(bp::extract<const Model&>(model)()), d_(m_), hstep_(h), substeps_(substeps), frame_id_(frame_id),
        v_max_(v_max), n_x_(n_x), n_nu_(n_nu), reach_(reach) {
    if (substeps < 1 || !(h > 0)) throw std::invalid_argument("reduced plant: substeps >= 1 and h > 0");
    if (frame_id < 0 || frame_id >= static_cast<int>(m_.nframes))
      throw std::invalid_argument("frame_id " + std::to_string(frame_id) + " is not a frame of the model");
    W_.setZero(m_.nv, n_nu);
    A_.setZero(n_nu, n_nu);
    rhs_.setZero(n_nu);
    ldlt_ = Eigen::LDLT<Matrix>(n_nu);
    a0_.setZero(m_.nv);
    vt_.setZero(m_.nv);
    qt_ = q_.map();
    X_.setZero(n_x);
    nu_.setZero(n_nu);
    nud_.setZero(n_nu);
  }

  // One control period from the state in the q, v arrays (the caller may have set it).
  bool advance(const double* tau_a, bool record) override {
    efforts_.hold(tau_a, tau_applied_.map());
    Map q = q_.map(), v = v_.map();
    if (!(fresh_ && q == q_out_ && v == v_out_)) {  // a state set from outside: start from it
      start_from(q.data());
      from_tree(q.data(), v.data(), X_, nu_);
      fresh_ = false;
    }
    bool ok = true;
    for (int s = 0; s < substeps_ && ok; ++s) {
      ok = acceleration(X_, nu_, nud_, s == 0 && fresh_);
      if (ok && record && s == 0) {
        const pinocchio::SE3 M = frame_placement(X_);
        Map pose = frame_pose_.map();
        pose.head<3>() = M.translation();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) pose[3 + 3 * r + c] = M.rotation()(r, c);
      }
      nu_ += hstep_ * nud_;
      integrate(X_, nu_, hstep_);
    }
    if (ok) ok = motion(X_, nu_);  // also the next period's first motion (fresh_)
    fresh_ = ok;
    if (!ok) {  // outside the reach, or a non-finite state: the caller reports the divergence
      v.setConstant(std::nan(""));
      return false;
    }
    q = q_out_ = qt_;
    v = v_out_ = vt_;
    return within_speed(v, v_max_);
  }

  // The tree acceleration a (nv) at the platform motion of the tree state (q, v) under actuator efforts
  // tau_a (saturated, friction included; they stay held), for the tests. Raises outside the reach.
  void tree_acceleration(bp::object q_in, bp::object v_in, bp::object tau_in, bp::object a_out) {
    Input q(q_in, m_.nq, "q"), v(v_in, m_.nv, "v"), tau(tau_in, efforts_.n_act(), "tau_a");
    Buffer a(a_out, m_.nv, "a", true);
    Vector X(n_x_), nu(n_nu_), nud(n_nu_);
    fresh_ = false;
    start_from((*q).data());
    from_tree((*q).data(), (*v).data(), X, nu);
    efforts_.hold((*tau).data(), tau_applied_.map());
    if (!acceleration(X, nu, nud)) throw std::runtime_error(std::string("the platform pose is ") + reach_);
    a.map() = W_ * nud + a0_;
  }

  // The tree state (q, v) of the platform motion (X, nu), the branches taken from the joint angles in
  // q_near (for the tests). Raises outside the reach.
  void tree_state(bp::object x_in, bp::object nu_in, bp::object q_near, bp::object q_out, bp::object v_out) {
    Input x(x_in, n_x_, "x"), nu(nu_in, n_nu_, "nu"), qn(q_near, m_.nq, "q_near");
    Buffer q(q_out, m_.nq, "q", true), v(v_out, m_.nv, "v", true);
    fresh_ = false;
    start_from((*qn).data());
    if (!motion(*x, *nu)) throw std::runtime_error(std::string("the platform pose is ") + reach_);
    q.map() = qt_;
    v.map() = vt_;
  }

  // Mean wall time [s] of one integration step (kinematics, the bodies' sums, the reduced solve, the
  // update) called from C++ at the current state with zero efforts: the plant's floor.
  double bare_step_seconds(int repeat) {
    Vector X = X_, nu = nu_, nud(n_nu_);
    fresh_ = false;
    tau_applied_.map().setZero();
    efforts_.hold(tau_applied_.map().data(), tau_applied_.map());
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeat; ++i) {
      acceleration(X, nu, nud);
      X = X_;  // from the same state each time
      integrate(X, nu_ + hstep_ * nud, hstep_);
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeat;
    if (!X.allFinite()) throw std::runtime_error("bare_step_seconds: a non-finite step");
    return t;
  }


 protected:
  // The branches to stay on: the joint angles of q.
  virtual void start_from(const double* q) = 0;
  // X, nu of a tree state.
  virtual void from_tree(const double* q, const double* v, Vector& X, Vector& nu) const = 0;
  // qt_, vt_ = W_ nu, W_, a0_ (and what add_bodies needs) at (X, nu); false outside the reach.
  virtual bool motion(const Eigen::Ref<const Vector>& X, const Eigen::Ref<const Vector>& nu) = 0;
  // Every body's share of A_ and rhs_ (add_body, or a family's own sums), at the last motion.
  virtual void add_bodies(const V3& g) = 0;
  // X moved for a step h [s] with the velocity nu.
  virtual void integrate(Vector& X, const Vector& nu, double h) const = 0;
  // The task frame's placement at X (world).
  virtual pinocchio::SE3 frame_placement(const Vector& X) = 0;

  void check_joint(int j) const {
    if (j < 1 || j >= static_cast<int>(m_.njoints)) throw std::invalid_argument("reduced plant: joint id out of range");
  }

  // One body's share of A and of W^T (M a0 + b) (add_body), or of the same in other coordinates
  // (body_share: A += G^T H, rhs -= G^T f into the caller's C x C matrix and C vector, e.g. a leg's joint
  // rates, which the caller then maps through its rows of W): inertia I (in its joint frame),
  // orientation R, origin velocity partials Jo with origin acceleration ao0 at nu_dot = 0, angular
  // velocity w, its partials Jw and angular acceleration alpha0 at nu_dot = 0 (all world). The partials
  // are 3 x C: a Partial (3 x n_nu), or a fixed-size matrix (Eigen then unrolls the products).
  template <class P, class MA, class VB>
  static void body_share(const pinocchio::Inertia& I, const M3& R, const Eigen::MatrixBase<P>& Jo, const V3& ao0,
                         const V3& w, const Eigen::MatrixBase<P>& Jw, const V3& alpha0, const V3& g,
                         MA&& A, VB&& rhs) {
    constexpr int C = P::ColsAtCompileTime;
    constexpr int C_MAX = C == Eigen::Dynamic ? MAX_NU : C;
    const Eigen::Index n = Jo.cols();
    const double m = I.mass();
    const M3 Ic = R * I.inertia().matrix() * R.transpose();
    const V3 r = R * I.lever();  // origin to centre of mass
    // G = [Jv; Jw] (Jv of the centre of mass: v_c = v_o + w x r), H = [m Jv; Ic Jw]: A += G^T H
    Eigen::Matrix<double, 6, C, 0, 6, C_MAX> G(6, n), H(6, n);
    G.template bottomRows<3>() = Jw;
    G.template topRows<3>().noalias() = Jo - pinocchio::skew(r) * Jw;
    H.template topRows<3>() = m * G.template topRows<3>();
    H.template bottomRows<3>().noalias() = Ic * Jw;
    const V3 ac0 = ao0 + alpha0.cross(r) + w.cross(w.cross(r));
    Eigen::Matrix<double, 6, 1> f;
    f << m * (ac0 - g), Ic * alpha0 + w.cross(Ic * w);
    A += G.transpose().lazyProduct(H);
    rhs.noalias() -= G.transpose() * f;
  }

  template <class P>
  void add_body(const pinocchio::Inertia& I, const M3& R, const Eigen::MatrixBase<P>& Jo, const V3& ao0, const V3& w,
                const Eigen::MatrixBase<P>& Jw, const V3& alpha0, const V3& g) {
    constexpr int C = P::ColsAtCompileTime;
    if constexpr (C == Eigen::Dynamic) {
      if (Jo.cols() > MAX_NU) throw std::logic_error("reduced plant: a Partial holds at most MAX_NU velocities");
      body_share(I, R, Jo, ao0, w, Jw, alpha0, g, A_.topLeftCorner(Jo.cols(), Jo.cols()), rhs_.head(Jo.cols()));
    } else {
      body_share(I, R, Jo, ao0, w, Jw, alpha0, g, A_.template topLeftCorner<C, C>(), rhs_.template head<C>());
    }
  }

  // fresh: the motion of (X, nu) is the one computed last.
  bool acceleration(const Vector& X, const Vector& nu, Vector& nud, bool fresh = false) {
    if (!fresh && !motion(X, nu)) return false;
    efforts_.at(qt_, vt_, tau_);
    A_.setZero();
    rhs_.noalias() = W_.transpose() * tau_;
    add_bodies(m_.gravity.linear());
    ldlt_.compute(A_);
    nud = ldlt_.solve(rhs_);
    return nud.allFinite();
  }

  bp::object model_obj_;  // keeps the Model alive
  const Model& m_;
  pinocchio::Data d_;  // forward kinematics, for a task frame off the platform
  double hstep_;
  int substeps_, frame_id_;
  double v_max_;
  Eigen::Index n_x_, n_nu_;
  const char* reach_;  // "outside the arms' reach", ...
  Vector X_, nu_, nud_, qt_, vt_, a0_, tau_, rhs_;
  Matrix W_, A_;
  Eigen::LDLT<Matrix> ldlt_;
  Vector q_out_, v_out_;  // the state last written to q, v
  bool fresh_ = false;    // qt_, vt_, W_, a0_ are the motion of (X_, nu_)
};

// The Python class of a ReducedPlant subclass T (its constructor: the base's arguments and its typed
// layout, T::Layout).
template <class T>
void export_reduced_plant(const char* name, const char* doc) {
  bp::class_<T, bp::bases<EffortStepper>, boost::noncopyable>(
      name, doc,
      bp::init<bp::object, bp::object, bp::object, bp::object, bp::object, bp::list, double, int, int, double,
               const typename T::Layout&>(
          (bp::arg("model"), "q", "v", "tau_applied", "frame_pose", "actuated_v", "h", "substeps", "frame_id", "v_max",
           "layout")))
      .def("tree_acceleration", &T::tree_acceleration, (bp::arg("q"), "v", "tau_a", "a_out"))
      .def("bare_step_seconds", &T::bare_step_seconds, bp::arg("repeat"),
           "Mean wall time [s] of one integration step called from C++ at the current state.")
      .def("tree_state", &T::tree_state, (bp::arg("x"), "nu", "q_near", "q_out", "v_out"));
}

}  // namespace reduced
}  // namespace parallel_dyn
