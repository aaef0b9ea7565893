// Bodies on serial legs as a plant in reduced coordinates (simulation/reduced.py SerialLegLayout reads the
// model). The tree is made of
//   - free flyers on the world: drivers (their pose and world twist are state), or welded to the world
//     by a 6-D closure (they follow it);
//   - legs: chains of revolute and prismatic joints from the world or a free flyer. A driving leg's joints
//     are state; every other leg ends in one closure (3-D or 6-D) on the world, a free flyer or a driving
//     leg's body, and its joints follow from the closure by Gauss-Newton on the leg's own small Jacobian
//     (started a step ahead, the first steps with the last solution's pseudo-inverse while they contract,
//     converged to 1e-13 m and rad: the closures hold at round-off).
// State: X = the drivers' configurations (7 per free flyer, 1 per joint), nu = their velocities (a free
// flyer's: world p_dot and omega, 6). Every body's orientation R, origin o, angular velocity w, origin
// velocity, their partials Jw, Jo with respect to nu, and its accelerations at nu_dot = 0 (alpha0, ao0)
// follow joint by joint, parents first:
//   revolute (world axis a):  w = w_p + a qd,  alpha0 = alpha0_p + w_p x a qd + a qdd0,
//                             ao0 = ao0_p + alpha0_p x r + w_p x (w_p x r)            (r = o - o_p)
//   prismatic:                w = w_p,  ao0 = ao0_p + alpha0_p x r + w_p x (w_p x r) + 2 w_p x a qd + a qdd0.
// A following leg's rates: J qd = (target point's velocity) - (the leaf point's velocity with the leg
// rigid on its base), J its (3 or 6) x n world Jacobian at the closure point, solved in least squares
// (exact: the system is consistent, J of full column rank); its drift qdd0 likewise from the points'
// accelerations at nu_dot = 0 (classical; at a consistent state the 6-D constraint's spatial form is the
// same). The reduced equations are reduced_plant.hpp's, summed body by body in Kane's form.

#include "reduced_plant.hpp"  // first: it includes Python.h

#include <limits>
#include <map>

namespace parallel_dyn {
namespace {

using namespace reduced;

enum Kind { FREE = 0, WELDED = 1, REVOLUTE = 2, PRISMATIC = 3 };
constexpr int MAX_ITERATIONS = 25;
constexpr double TOL = 1e-13;  // closure residual at convergence [m, rad] (times 1 + the point's distance)

using Row = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, MAX_NU>;
using LegJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using LegVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using LegRhs = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, MAX_NU>;

struct Body {  // a joint's body at the last motion (world frame)
  M3 R = M3::Identity();
  V3 o = V3::Zero(), w = V3::Zero(), vo = V3::Zero(), alpha0 = V3::Zero(), ao0 = V3::Zero();
  Partial Jw, Jo;
  Eigen::Index lo = 0, hi = 0;  // the partials' columns that may be non-zero: [lo, hi)
};

// [lo, hi) grown to cover [lo2, hi2) (an empty range: hi <= lo).
inline void cover(Eigen::Index& lo, Eigen::Index& hi, Eigen::Index lo2, Eigen::Index hi2) {
  if (hi2 <= lo2) return;
  if (hi <= lo) {
    lo = lo2;
    hi = hi2;
  } else {
    lo = std::min(lo, lo2);
    hi = std::max(hi, hi2);
  }
}

struct Joint {
  int id, kind, iq, iv, col;  // col: a driver's first nu index, -1 for a following leg's joint
  int xo = -1;                // a driver's first X index
  V3 axis = V3::Zero();       // in the joint frame (revolute, prismatic)
  pinocchio::SE3 weld;        // WELDED: the body's placement in the world
  // at the last motion (revolute, prismatic): world axis, offset from the parent's origin, coordinate,
  // rate, drift, rate partials
  V3 aw = V3::Zero(), r = V3::Zero();
  double q = 0, qd = 0, qdd0 = 0;
  Row W;
};

struct Leg {
  int first, n, rows;           // its joints are joints_[first, first + n); rows 3 or 6
  int target;                   // the joint whose body it closes on (0: the world)
  pinocchio::SE3 leaf, anchor;  // the closure frames in the last joint's and the target's frames
  V3 p = V3::Zero();            // the closure point (world), at the last motion
  LegJacobian J, pinv;          // pinv = (J^T J)^-1 J^T, at the solution
  Eigen::LLT<LegJacobian> normal;  // of J^T J
  bool chord = false;           // pinv is from a nearby configuration (the last step's)
  Eigen::Index lo = 0, hi = 0;  // the columns of nu its joints' rates depend on
};

class SerialLegPlant : public ReducedPlant {
 public:
  // layout: a dict (simulation/reduced.py SerialLegLayout): joint, kind, col (per entry, parents first:
  // welded free flyers, the drivers, then the following legs' joints leg by leg); axis (3 per entry); weld
  // (12 per entry: t, R row-major; the welded body's world placement); leg_first, leg_n, leg_rows,
  // leg_target (per leg); leg_leaf, leg_anchor (12 per leg: t, R row-major); n_x, n_nu.
  SerialLegPlant(bp::object model, bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
                 bp::list actuated_v, double h, int substeps, int frame_id, double v_max, bp::dict layout)
      : ReducedPlant(model, q, v, tau_applied, frame_pose, actuated_v, h, substeps, frame_id, v_max,
                     bp::extract<int>(layout["n_x"]), bp::extract<int>(layout["n_nu"]),
                     "outside the legs' reach, or a leg is singular"),
        body_(m_.njoints) {
    for (auto& B : body_) B.Jw = B.Jo = Partial::Zero(3, n_nu_);
    const std::vector<int> id = ints(layout["joint"]), kind = ints(layout["kind"]), col = ints(layout["col"]);
    const Eigen::Index n = static_cast<Eigen::Index>(id.size());
    Buffer axis(layout["axis"], 3 * n, "axis", false), weld(layout["weld"], 12 * n, "weld", false);
    int xo = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      check_joint(id[k]);
      Joint J;
      J.id = id[k];
      J.kind = kind.at(k);
      J.iq = m_.joints[J.id].idx_q();
      J.iv = m_.joints[J.id].idx_v();
      J.col = col.at(k);
      J.axis = axis.map().segment<3>(3 * k);
      J.weld = placement(weld.map().data() + 12 * k);
      J.W = Row::Zero(n_nu_);
      const int nq = J.kind == FREE || J.kind == WELDED ? 7 : 1, nv = nq == 7 ? 6 : 1;
      if (J.kind < FREE || J.kind > PRISMATIC || m_.joints[J.id].nq() != nq || J.col + nv > n_nu_)
        throw std::invalid_argument("SerialLegPlant: joint " + m_.names[J.id] + " does not fit its kind or column");
      if (J.col >= 0) {
        J.xo = xo;
        xo += nq;
      }
      joints_.push_back(J);
    }
    if (xo != n_x_) throw std::invalid_argument("SerialLegPlant: the drivers' coordinates are not n_x");
    const std::vector<int> first = ints(layout["leg_first"]), count = ints(layout["leg_n"]),
                           rows = ints(layout["leg_rows"]), target = ints(layout["leg_target"]);
    Buffer leaf(layout["leg_leaf"], 12 * static_cast<Eigen::Index>(first.size()), "leg_leaf", false),
        anchor(layout["leg_anchor"], 12 * static_cast<Eigen::Index>(first.size()), "leg_anchor", false);
    for (size_t k = 0; k < first.size(); ++k) {
      Leg L;
      L.first = first[k];
      L.n = count.at(k);
      L.rows = rows.at(k);
      L.target = target.at(k);
      if (L.first < 0 || L.n < 1 || L.first + L.n > n || (L.rows != 3 && L.rows != 6) || L.n > L.rows ||
          L.target < 0 || L.target >= static_cast<int>(m_.njoints))
        throw std::invalid_argument("SerialLegPlant: leg " + std::to_string(k) + " is malformed");
      L.leaf = placement(leaf.map().data() + 12 * k);
      L.anchor = placement(anchor.map().data() + 12 * k);
      legs_.push_back(L);
    }
    const Map qm = q_.map();
    start_from(qm.data());
    from_tree(qm.data(), v_.map().data(), X_, nu_);
  }

 protected:
  static pinocchio::SE3 placement(const double* g) { return pinocchio::SE3(rows3(g + 3), V3(g[0], g[1], g[2])); }

  void start_from(const double* q) override {
    for (auto& L : legs_) L.chord = false;
    for (auto& J : joints_) {
      if (J.kind >= REVOLUTE) J.q = q[J.iq];
      if (J.kind == WELDED) quat_[J.id] = Eigen::Quaterniond(q[J.iq + 6], q[J.iq + 3], q[J.iq + 4], q[J.iq + 5]);
    }
  }

  void from_tree(const double* q, const double* v, Vector& X, Vector& nu) const override {
    for (const auto& J : joints_) {
      if (J.col < 0) continue;
      if (J.kind == FREE) {
        X.segment<7>(J.xo) = Eigen::Map<const Eigen::Matrix<double, 7, 1>>(q + J.iq);
        const M3 R = free_flyer_rotation(q + J.iq);
        nu.segment<3>(J.col) = R * Eigen::Map<const V3>(v + J.iv);
        nu.segment<3>(J.col + 3) = R * Eigen::Map<const V3>(v + J.iv + 3);
      } else {
        X[J.xo] = q[J.iq];
        nu[J.col] = v[J.iv];
      }
    }
  }

  // The body of a revolute or prismatic joint at its coordinate J.q (orientation, origin, world axis).
  void place(Joint& J) {
    const Body& P = body_[m_.parents[J.id]];
    const pinocchio::SE3& M = m_.jointPlacements[J.id];
    Body& B = body_[J.id];
    const M3 Rpl = P.R * M.rotation();
    J.aw = Rpl * J.axis;
    B.o = P.o + P.R * M.translation();
    if (J.kind == REVOLUTE) {
      B.R = Rpl * Eigen::AngleAxisd(J.q, J.axis).toRotationMatrix();
    } else {
      B.R = Rpl;
      B.o += J.aw * J.q;
    }
    J.r = B.o - P.o;
  }

  // Its velocities and partials (J.qd, J.W set).
  void move(const Joint& J) {
    const Body& P = body_[m_.parents[J.id]];
    Body& B = body_[J.id];
    B.w = P.w;
    B.Jw = P.Jw;
    B.vo = P.vo + P.w.cross(J.r);
    B.Jo = P.Jo;
    for (Eigen::Index c = P.lo; c < P.hi; ++c) B.Jo.col(c) -= J.r.cross(P.Jw.col(c));
    if (J.kind == REVOLUTE) {
      B.w += J.aw * J.qd;
      B.Jw.noalias() += J.aw * J.W;
    } else {
      B.vo += J.aw * J.qd;
      B.Jo.noalias() += J.aw * J.W;
    }
  }

  // Its accelerations at nu_dot = 0 (J.qdd0 set).
  void accelerate(const Joint& J) {
    const Body& P = body_[m_.parents[J.id]];
    Body& B = body_[J.id];
    B.alpha0 = P.alpha0;
    B.ao0 = P.ao0 + P.alpha0.cross(J.r) + P.w.cross(P.w.cross(J.r));
    if (J.kind == REVOLUTE) {
      B.alpha0 += P.w.cross(J.aw) * J.qd + J.aw * J.qdd0;
    } else {
      B.ao0 += 2.0 * P.w.cross(J.aw) * J.qd + J.aw * J.qdd0;
    }
  }

  // A body rigidly placed at M in the world, moving with body T's motion (T welded to it).
  void carry(Body& B, const Body& T, const pinocchio::SE3& M) {
    B.R = M.rotation();
    B.o = M.translation();
    const V3 r = B.o - T.o;
    B.w = T.w;
    B.Jw = T.Jw;
    B.vo = T.vo + T.w.cross(r);
    B.Jo = T.Jo;
    for (Eigen::Index c = T.lo; c < T.hi; ++c) B.Jo.col(c) -= r.cross(T.Jw.col(c));
    B.lo = T.lo;
    B.hi = T.hi;
    B.alpha0 = T.alpha0;
    B.ao0 = T.ao0 + T.alpha0.cross(r) + T.w.cross(T.w.cross(r));
  }

  // A point p's velocity partials as body B carries it (3 linear rows; with rows == 6, then B's 3 angular).
  void point_partials(const Body& B, const V3& p, LegRhs& partials, int rows) const {
    const V3 r = p - B.o;
    partials.setZero();
    for (Eigen::Index c = B.lo; c < B.hi; ++c) partials.col(c).head<3>() = B.Jo.col(c) - r.cross(B.Jw.col(c));
    if (rows == 6) partials.bottomRows<3>() = B.Jw;
  }

  // Its classical acceleration at nu_dot = 0 (then B's angular one, with rows == 6).
  LegVector point_acceleration(const Body& B, const V3& p, int rows) const {
    const V3 r = p - B.o;
    LegVector acc(rows);
    acc.head<3>() = B.ao0 + B.alpha0.cross(r) + B.w.cross(B.w.cross(r));
    if (rows == 6) acc.tail<3>() = B.alpha0;
    return acc;
  }

  // The leg's joints from its closure: Gauss-Newton from their last values, the first steps with the
  // last solution's pseudo-inverse (a chord step: no factorisation) while it contracts; false if it does
  // not converge or the leg is singular there. Leaves L.J, L.pinv, L.p at the solution.
  bool solve(Leg& L) {
    const Body& T = body_[L.target];
    const pinocchio::SE3 goal = pinocchio::SE3(T.R, T.o) * L.anchor;
    const double tol = TOL * (1.0 + goal.translation().norm());
    LegVector res(L.rows);
    double last = std::numeric_limits<double>::infinity();
    for (int it = 0;; ++it) {
      for (int k = 0; k < L.n; ++k) place(joints_[L.first + k]);
      const Body& E = body_[joints_[L.first + L.n - 1].id];
      L.p = E.o + E.R * L.leaf.translation();
      res.head<3>() = goal.translation() - L.p;
      if (L.rows == 6) {  // sin(angle) axis of the rotation left to go: zero with it, its Jacobian I there
        const M3 E_left = goal.rotation() * (E.R * L.leaf.rotation()).transpose();
        res.tail<3>() = 0.5 * V3(E_left(2, 1) - E_left(1, 2), E_left(0, 2) - E_left(2, 0), E_left(1, 0) - E_left(0, 1));
      }
      const double e = res.cwiseAbs().maxCoeff();
      if (!(e < std::numeric_limits<double>::infinity()) || it > MAX_ITERATIONS) return false;
      const bool done = e <= tol;
      if (!done && L.chord && it < 4 && e < 1e-3 * last) {  // the chord step still contracts
        last = e;
        const LegVector dq = L.pinv * res;
        for (int k = 0; k < L.n; ++k) joints_[L.first + k].q += dq[k];
        continue;
      }
      last = e;
      jacobian(L);
      L.normal.compute(L.J.transpose() * L.J);
      const auto D = L.normal.matrixLLT().diagonal();
      if (L.normal.info() != Eigen::Success || !(D.minCoeff() > 1e-6 * D.maxCoeff())) return false;  // singular
      if (done) {
        L.pinv = L.normal.solve(L.J.transpose());
        L.chord = true;
        return true;
      }
      const LegVector dq = L.normal.solve(L.J.transpose() * res);
      for (int k = 0; k < L.n; ++k) joints_[L.first + k].q += dq[k];
    }
  }

  // The leg's world Jacobian at its closure point L.p (3 or 6 rows: linear, then angular).
  void jacobian(Leg& L) const {
    L.J.resize(L.rows, L.n);
    for (int k = 0; k < L.n; ++k) {
      const Joint& J = joints_[L.first + k];
      if (J.kind == REVOLUTE) {
        L.J.col(k).head<3>() = J.aw.cross(L.p - body_[J.id].o);
        if (L.rows == 6) L.J.col(k).tail<3>() = J.aw;
      } else {
        L.J.col(k).head<3>() = J.aw;
        if (L.rows == 6) L.J.col(k).tail<3>().setZero();
      }
    }
  }

  bool motion(const Eigen::Ref<const Vector>& X, const Eigen::Ref<const Vector>& nu) override {
    if (!X.allFinite() || !nu.allFinite()) return false;
    W_.setZero();
    a0_.setZero();
    for (auto& J : joints_) {
      Body& B = body_[J.id];
      if (J.kind == FREE) {
        B.R = free_flyer_rotation(X.data() + J.xo);
        B.o = X.segment<3>(J.xo);
        B.vo = nu.segment<3>(J.col);
        B.w = nu.segment<3>(J.col + 3);
        B.Jo = Partial::Zero(3, n_nu_);
        B.Jw = Partial::Zero(3, n_nu_);
        B.Jo.middleCols<3>(J.col).setIdentity();
        B.Jw.middleCols<3>(J.col + 3).setIdentity();
        B.alpha0.setZero();
        B.ao0.setZero();
        B.lo = J.col;
        B.hi = J.col + 6;
        qt_.segment<7>(J.iq) = X.segment<7>(J.xo);
      } else if (J.kind == WELDED) {
        carry(B, body_[0], J.weld);
        Eigen::Quaterniond qn(B.R);
        if (qn.dot(quat_[J.id]) < 0) qn.coeffs() *= -1.0;
        qt_.segment<3>(J.iq) = B.o;
        qt_.segment<4>(J.iq + 3) = qn.coeffs();
      } else if (J.col >= 0) {  // a driving leg's joint
        J.q = X[J.xo];
        J.qd = nu[J.col];
        J.W = Row::Unit(n_nu_, J.col);
        place(J);
        B.lo = body_[m_.parents[J.id]].lo;
        B.hi = body_[m_.parents[J.id]].hi;
        cover(B.lo, B.hi, J.col, J.col + 1);
        move(J);
        accelerate(J);
      }
      if (J.kind <= WELDED) tree_rows(J, B);
    }
    for (auto& L : legs_) {
      if (!solve(L)) return false;
      // rates: J qd = (target point's motion) - (the leaf point's, the leg rigid on its base)
      const Body& base = body_[m_.parents[joints_[L.first].id]];
      L.lo = base.lo;
      L.hi = base.hi;
      cover(L.lo, L.hi, body_[L.target].lo, body_[L.target].hi);
      LegRhs Pt(L.rows, n_nu_), Pb(L.rows, n_nu_);
      point_partials(body_[L.target], L.p, Pt, L.rows);
      point_partials(base, L.p, Pb, L.rows);
      const LegRhs Wl = L.pinv * (Pt - Pb);
      for (int k = 0; k < L.n; ++k) {
        Joint& J = joints_[L.first + k];
        Body& B = body_[J.id];
        B.lo = L.lo;
        B.hi = L.hi;
        J.W = Wl.row(k);
        J.qd = J.W.dot(nu);
        J.qdd0 = 0;
        move(J);
        accelerate(J);
      }
      // the drift: the same with accelerations, the leaf point's at zero leg accelerations
      const LegVector qdd0 = L.pinv * (point_acceleration(body_[L.target], L.p, L.rows) -
                                       point_acceleration(body_[joints_[L.first + L.n - 1].id], L.p, L.rows));
      for (int k = 0; k < L.n; ++k) {
        Joint& J = joints_[L.first + k];
        J.qdd0 = qdd0[k];
        accelerate(J);
      }
    }
    for (const auto& J : joints_) {
      if (J.kind < REVOLUTE) continue;
      qt_[J.iq] = J.q;
      W_.row(J.iv) = J.W;
      a0_[J.iv] = J.qdd0;
    }
    vt_.noalias() = W_ * nu;
    return qt_.allFinite() && vt_.allFinite();
  }

  // A free flyer's tree rows: its velocity is (R^T v_o, R^T w) (local), whose derivative at nu_dot = 0 is
  // (R^T ao0 - (R^T w) x (R^T v_o), R^T alpha0).
  void tree_rows(const Joint& J, const Body& B) {
    const M3 Rt = B.R.transpose();
    W_.block(J.iv, 0, 3, n_nu_) = Rt * B.Jo;
    W_.block(J.iv + 3, 0, 3, n_nu_) = Rt * B.Jw;
    a0_.segment<3>(J.iv) = Rt * B.ao0 - (Rt * B.w).cross(Rt * B.vo);
    a0_.segment<3>(J.iv + 3) = Rt * B.alpha0;
  }

  void add_bodies(const V3& g) override {
    for (const auto& J : joints_) {
      const pinocchio::Inertia& I = m_.inertias[J.id];
      if (I.mass() == 0.0 && I.inertia().data().isZero(0.0)) continue;  // a massless link (a U joint's cross)
      const Body& B = body_[J.id];
      if (B.hi > B.lo) add_body(I, B.R, B.Jo, B.ao0, B.w, B.Jw, B.alpha0, g, B.lo, B.hi - B.lo);
    }
  }

  void integrate(Vector& X, const Vector& nu, double h) const override {
    for (auto& J : joints_) {
      if (J.col < 0) {  // a following leg's joint: its next Gauss-Newton starts a step ahead
        if (J.kind >= REVOLUTE) J.q += h * J.W.dot(nu);
      } else if (J.kind == FREE) {
        integrate_free_flyer(X.data() + J.xo, nu.segment<3>(J.col), nu.segment<3>(J.col + 3), h);
      } else {
        X[J.xo] += h * nu[J.col];
      }
    }
  }

  pinocchio::SE3 frame_placement(const Vector&) override {  // at the last motion (of X)
    const pinocchio::FrameIndex f = static_cast<pinocchio::FrameIndex>(frame_id_);
    const Body& B = body_[m_.frames[f].parentJoint];
    return pinocchio::SE3(B.R, B.o) * m_.frames[f].placement;
  }

 private:
  mutable std::vector<Joint> joints_;  // integrate() moves the following legs' starting values
  std::vector<Leg> legs_;
  std::vector<Body> body_;  // by joint id; 0: the world, at rest
  std::map<int, Eigen::Quaterniond> quat_;  // a welded free flyer's quaternion sign, as the caller's q had it
};

}  // namespace

void export_serial_leg_plant() {
  reduced::export_reduced_plant<SerialLegPlant>(
      "SerialLegPlant", "Bodies on serial legs in reduced coordinates (see serial_leg_plant.cpp).");
}

}  // namespace parallel_dyn
