// The generic exact reduced plant: any kinematic tree whose loops are closed by holonomic closures
// (3-D points and 6-D welds, Pinocchio's RigidConstraintModel pairs; masked points, the rows of a point
// along some axes of its first frame; joint couplings, polynomial rows between two joints' coordinates),
// in reduced coordinates.
//
// Rows (world frame): a point's d = p2 - p1 [m]; a weld's d and R1 log3(R1^T R2) [rad]; a masked point's
// n_k . d for its kept axes k, n_k = R1 e_k turning with body 1 (so its Jacobian row is
// n^T (J_p2 - J_p1) + (n x d)^T J_w1 and its drift adds 2 (w1 x n) . (v2 - v1) + (alpha1 x n + w1 x (w1 x n)) . d;
// d is not zero along the masked-out axes); then each coupling's (q_j - o0) - P(q_w - o1) [rad or m]
// (Jacobian e_j - P' e_w, drift -P'' v_w^2), as closure.py stacks them.
//
// State: the whole tree configuration q (nq) and the independent velocities nu = v[ind] (n_i = nv - rank J_c).
// The velocity columns split into dependent ones (dep, one per independent closure row) and independent
// ones (ind), chosen by a column-pivoted Gram-Schmidt on the closure Jacobian J_c (world frame) that takes
// the dependent columns among those that the fewest closures share first (a leg's own joints before the
// platform's: each leg then follows its own closure), passive before actuated, each with a residual norm
// >= ACCEPT of its own norm. The rows kept are the dependent columns' pivots (redundant rows dropped: the
// closure manifold has constant rank). The dependent Jacobian J_d = J_c[rows, dep] is permuted to block
// triangular form (a matching, then Tarjan's strongly connected components on the structural pattern:
// the supports of each closure's two joints), so each leg's joints are solved from a 3 x 3 or 6 x 6 block
// of their own. The partition is chosen again when a block's conditioning (min/max |U_kk| of its LU) falls
// below half its value when chosen (a leg's singularity, a four-bar's turning point; integrating in degrading coordinates
// loses energy), nu then re-read from v at that configuration.
//
// Each step (semi-implicit Euler, as every plant here):
//   nu+ = nu + h nu_dot;  q+ = q (+) h W(q) nu+;  then Newton on the closure rows over the dependent
//   columns (the last factorisation first, a fresh one after 3 iterations) until |r|_inf <= tol (the
//   caller's, 1e-13 m and rad);  v+ = W(q+) nu+.
// W = [I on ind; -J_d^-1 J_i on dep] (nv x n_i); the drift a0 = W_dot nu (ind: 0, dep: -J_d^-1 J_c_dot v)
// comes from the bodies' bias accelerations at nu_dot = 0; with a = W nu_dot + a0 the closure forces drop
// out of W^T (M a + b - tau) = 0:
//   (W^T M W) nu_dot = W^T (tau - b - M a0),
// summed body by body in the world frame (Kane's form, kane_sums: M and b never formed), or, as the
// second formulation (set_kane(false), and for joints whose motion subspace moves in their body), from
// crba's upper triangle (its products follow the tree's sparsity: row k has entries in
// [k, k + nvSubtree_fromRow[k]) only) and b = rnea(q, v, 0). No Baumgarte term, no projection: the closure
// holds at round-off. Its accelerations equal constraintDynamics' at every consistent state
// (tests/test_generic_plant.py).
#include "buffers.hpp"  // first: it includes Python.h

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/spatial/explog.hpp>

#include "joint_inertia.hpp"
#include "stepper.hpp"

namespace parallel_dyn {
namespace {

using Model = pinocchio::Model;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;

constexpr double ACCEPT = 0.1;    // a dependent column's residual norm, relative to its own, to be taken first
constexpr double RANK_TOL = 1e-9;  // a pivot's residual, relative to the largest column norm, that still counts to the rank
constexpr double DEGRADE = 0.5;    // re-partition when a block's conditioning falls below this fraction of its first

// One closure as the plant takes it (a Python object: pin.RigidConstraintModel's kind and pairs; a masked
// point's kept axes of its anchor-1 frame).
struct Closure {
  int rows = 3;  // 3: a point; 6: a weld
  int joint1 = 0, joint2 = 0;
  pinocchio::SE3 placement1 = pinocchio::SE3::Identity(), placement2 = pinocchio::SE3::Identity();
  std::string name;  // in messages
  std::string axes;  // a masked point: the kept axes of anchor 1's frame ("xy"); empty: every row (world frame)
  std::vector<int> mask;  // axes as indices 0-2
  Closure() = default;
  Closure(int rows_, int j1, const pinocchio::SE3& M1, int j2, const pinocchio::SE3& M2, const std::string& name_,
          const std::string& axes_ = "")
      : rows(rows_), joint1(j1), joint2(j2), placement1(M1), placement2(M2), name(name_), axes(axes_) {
    if (rows != 3 && rows != 6) throw std::invalid_argument("Closure: rows must be 3 (point) or 6 (weld)");
    if (axes.empty()) return;
    if (rows != 3) throw std::invalid_argument("Closure " + name + ": axes mask a point (rows 3), not a weld");
    for (char a : axes) {
      const int k = a == 'x' ? 0 : a == 'y' ? 1 : a == 'z' ? 2 : -1;
      if (k < 0 || std::find(mask.begin(), mask.end(), k) != mask.end())
        throw std::invalid_argument("Closure " + name + ": axes '" + axes + "' is not a subset of 'xyz', each once");
      mask.push_back(k);
    }
  }
  int n_rows() const { return mask.empty() ? rows : static_cast<int>(mask.size()); }
};

// One joint coupling (robot.Coupling): the row (q[iq] - origin0) - sum_k polycoef[k] (q[iq_with] - origin1)^k
// [rad or m] of 1-DOF joints (iq_with, iv_with = -1: none, the joint held at origin0 + polycoef[0]).
struct Coupling {
  int iq = 0, iv = 0, iq_with = -1, iv_with = -1;
  std::vector<double> polycoef;
  double origin0 = 0.0, origin1 = 0.0;
  std::string name;
  Coupling() = default;
  Coupling(int iq_, int iv_, int iq_with_, int iv_with_, const bp::object& coef, double o0, double o1,
           const std::string& name_)
      : iq(iq_), iv(iv_), iq_with(iq_with_), iv_with(iv_with_), origin0(o0), origin1(o1), name(name_) {
    for (long k = 0; k < bp::len(coef); ++k) polycoef.push_back(bp::extract<double>(coef[k]));
    if ((iq_with < 0) != (iv_with < 0)) throw std::invalid_argument("Coupling " + name + ": iq_with and iv_with both or neither");
  }
  // (P, P', P'') at x = q[iq_with] - origin1, by Horner's rule (x = 0 without a second joint).
  void polynomial(double x, double& p, double& dp, double& ddp) const {
    p = dp = ddp = 0.0;
    for (auto k = polycoef.size(); k-- > 0;) {
      ddp = ddp * x + 2.0 * dp;
      dp = dp * x + p;
      p = p * x + polycoef[k];
    }
  }
};

struct ClosureIndex {  // a closure's rows and the velocity columns its two ends move with
  Closure c;
  int row0 = 0, n = 3;  // its first row, how many
  std::vector<int> cols1, cols2, cols;  // supports of joint1, joint2, their union (sorted)
};

// One end of a closure, world frame: the anchor point, its velocity and classical acceleration at
// nu_dot = 0, the body's angular velocity and acceleration, the anchor frame's rotation.
struct EndMotion {
  V3 p, vel, acc, w, alpha;
  M3 R;
};

// LU with partial pivoting of a small dense block, in place (Eigen's dynamic-size kernels cost more than
// the arithmetic of a 3 x 3 leg block); `conditioning` is min |U_kk| / max |U_kk|, a cheap proxy of rcond.
struct SmallLU {
  RowMatrix lu;
  std::vector<int> perm;
  double conditioning = 0.0;

  bool compute() {
    const auto n = lu.rows();
    perm.resize(static_cast<std::size_t>(n));
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index p = k;
      for (Eigen::Index i = k + 1; i < n; ++i)
        if (std::abs(lu(i, k)) > std::abs(lu(p, k))) p = i;
      perm[static_cast<std::size_t>(k)] = static_cast<int>(p);
      if (p != k) lu.row(p).swap(lu.row(k));
      const double piv = lu(k, k);
      lo = std::min(lo, std::abs(piv));
      hi = std::max(hi, std::abs(piv));
      if (!(piv != 0.0)) {
        conditioning = 0.0;
        return false;
      }
      for (Eigen::Index i = k + 1; i < n; ++i) {
        const double f = (lu(i, k) /= piv);
        if (f != 0.0) lu.row(i).tail(n - k - 1) -= f * lu.row(k).tail(n - k - 1);
      }
    }
    conditioning = n ? lo / hi : 1.0;
    return std::isfinite(conditioning);
  }

  // B x = b in place on the rows of b (nb x any, row-major or a vector).
  template <class R>
  void solve(R& b) const {
    const auto n = lu.rows();
    for (Eigen::Index k = 0; k < n; ++k)
      if (perm[static_cast<std::size_t>(k)] != k) b.row(k).swap(b.row(perm[static_cast<std::size_t>(k)]));
    for (Eigen::Index i = 1; i < n; ++i)
      for (Eigen::Index k = 0; k < i; ++k)
        if (lu(i, k) != 0.0) b.row(i) -= lu(i, k) * b.row(k);
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      for (Eigen::Index k = i + 1; k < n; ++k)
        if (lu(i, k) != 0.0) b.row(i) -= lu(i, k) * b.row(k);
      b.row(i) /= lu(i, i);
    }
  }
};

// One diagonal block of J_d's block-triangular form: solved after the blocks its rows' `up` columns belong to.
struct Block {
  std::vector<int> rows, cols, up;  // closure rows, its dependent columns, earlier blocks' dependent columns
  SmallLU lu;
  RowMatrix rhs;
  Vector rhs1;
  double conditioning0 = 1.0;
};

// The bodies whose partial twists can be non-zero in the same independent columns (W's structural
// pattern along their supports: one leg's bodies, a platform's) and the armature rows among them: Kane's
// product G^T G is summed group by group over its own columns (two legs moving with their own 8 columns
// of 16 cost a quarter of the dense product).
struct ColumnGroup {
  std::vector<int> cols;  // columns of nu
  Eigen::Index capacity = 0;  // rows: 6 a body, one an armature
  Matrix G;
  Eigen::Index rows = 0;  // filled this step
  Eigen::Matrix<double, 6, Eigen::Dynamic> P;  // a body's partial twist on these columns
};

// A = V diag(d) V^T for a symmetric 3 x 3 A, by cyclic Jacobi rotations (accurate to round-off whatever
// its conditioning: a thin rod's inertia; Eigen's solvers cost this file seconds of compile time).
inline void symmetric_eigen3(M3 A, M3& V, V3& d) {
  V.setIdentity();
  for (int sweep = 0; sweep < 60; ++sweep) {
    const double off = A(0, 1) * A(0, 1) + A(0, 2) * A(0, 2) + A(1, 2) * A(1, 2);
    if (!(off > 1e-36 * A.squaredNorm())) break;
    for (int p = 0; p < 2; ++p)
      for (int r = p + 1; r < 3; ++r) {
        if (A(p, r) == 0.0) continue;
        const double theta = (A(r, r) - A(p, p)) / (2.0 * A(p, r));
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A G, then G^T A, V <- V G (G the rotation in the (p, r) plane)
          const double akp = A(k, p), akr = A(k, r);
          A(k, p) = c * akp - s * akr;
          A(k, r) = s * akp + c * akr;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = A(p, k), ark = A(r, k);
          A(p, k) = c * apk - s * ark;
          A(r, k) = s * apk + c * ark;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = V(k, p), vkr = V(k, r);
          V(k, p) = c * vkp - s * vkr;
          V(k, r) = s * vkp + c * vkr;
        }
      }
  }
  d = A.diagonal();
}

std::vector<int> support_columns(const Model& m, int joint) {
  std::vector<int> out;
  if (joint <= 0) return out;
  for (const auto j : m.supports[static_cast<std::size_t>(joint)]) {
    if (j == 0) continue;
    for (int k = 0; k < m.joints[j].nv(); ++k) out.push_back(m.joints[j].idx_v() + k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

class GenericPlant : public EffortStepper {
 public:
  GenericPlant(bp::object model, bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
               bp::list actuated_v, double h, int substeps, int frame_id, double v_max, bp::list closures,
               bp::list couplings, bp::list priority, double tol)
      : EffortStepper(q, v, tau_applied, frame_pose, bp::extract<const Model&>(model)().nq,
                      bp::extract<const Model&>(model)().nv, actuated_v),
        model_obj_(model), m_(bp::extract<const Model&>(model)()), d_(m_), h_(h), substeps_(substeps), frame_id_(frame_id), v_max_(v_max), tol_(tol) {
    if (substeps < 1 || !(h > 0)) throw std::invalid_argument("generic plant: substeps >= 1 and h > 0");
    if (frame_id < 0 || frame_id >= static_cast<int>(m_.nframes))
      throw std::invalid_argument("frame_id " + std::to_string(frame_id) + " is not a frame of the model");
    if (!(tol > 0)) throw std::invalid_argument("generic plant: tol > 0");
    int row = 0;
    for (long k = 0; k < bp::len(closures); ++k) {
      ClosureIndex ci;
      ci.c = bp::extract<const Closure&>(closures[k]);
      for (int j : {ci.c.joint1, ci.c.joint2})
        if (j < 0 || j >= static_cast<int>(m_.njoints))
          throw std::invalid_argument("closure " + std::to_string(k) + ": joint id " + std::to_string(j) + " out of range");
      ci.row0 = row;
      ci.n = ci.c.n_rows();
      row += ci.n;
      ci.cols1 = support_columns(m_, ci.c.joint1);
      ci.cols2 = support_columns(m_, ci.c.joint2);
      std::set_union(ci.cols1.begin(), ci.cols1.end(), ci.cols2.begin(), ci.cols2.end(), std::back_inserter(ci.cols));
      closures_.push_back(ci);
    }
    coupling_row0_ = row;
    for (long k = 0; k < bp::len(couplings); ++k) {
      couplings_.push_back(bp::extract<const Coupling&>(couplings[k]));
      const Coupling& c = couplings_.back();
      for (int iv : {c.iv, c.iv_with})
        if (iv >= m_.nv) throw std::invalid_argument("coupling " + c.name + ": velocity index out of range");
      for (int iq : {c.iq, c.iq_with})
        if (iq >= m_.nq) throw std::invalid_argument("coupling " + c.name + ": configuration index out of range");
      if (c.iq < 0 || c.iv < 0) throw std::invalid_argument("coupling " + c.name + ": its joint's indices are needed");
      ++row;
    }
    n_rows_ = row;
    if (bp::len(priority) != m_.nv) throw std::invalid_argument("generic plant: priority needs one entry per velocity");
    for (long k = 0; k < bp::len(priority); ++k) priority_.push_back(bp::extract<int>(priority[k]));
    structural_.assign(static_cast<std::size_t>(n_rows_), std::vector<char>(static_cast<std::size_t>(m_.nv), 0));
    for (const auto& ci : closures_)
      for (int r = 0; r < ci.n; ++r)
        for (int c : ci.cols) structural_[ci.row0 + r][c] = 1;
    for (std::size_t k = 0; k < couplings_.size(); ++k)
      for (int c : {couplings_[k].iv, couplings_[k].iv_with})
        if (c >= 0) structural_[coupling_row0_ + static_cast<int>(k)][c] = 1;
    J_.setZero(n_rows_, m_.nv);
    r_.setZero(n_rows_);
    gamma_.setZero(n_rows_);
    vt_.setZero(m_.nv);
    a0_.setZero(m_.nv);
    tau_.setZero(m_.nv);
    b_.setZero(m_.nv);
    dq_.setZero(m_.nv);
    zero_.setZero(m_.nv);
    qt_ = q_.map();
    qnext_ = qt_;
    static const std::vector<std::string> fixed_subspace = {
        "JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned", "JointModelRUBX",
        "JointModelRUBY", "JointModelRUBZ", "JointModelRevoluteUnboundedUnaligned", "JointModelPX", "JointModelPY",
        "JointModelPZ", "JointModelPrismaticUnaligned", "JointModelFreeFlyer", "JointModelSpherical",
        "JointModelTranslation"};
    const auto nj = static_cast<std::size_t>(m_.njoints);
    for (std::size_t i = 1; i < nj; ++i)
      if (std::find(fixed_subspace.begin(), fixed_subspace.end(), m_.joints[i].shortname()) == fixed_subspace.end())
        kane_ = false;
    kane_possible_ = kane_;
    Vw_.assign(nj, pinocchio::Motion::Zero());
    Aw_.assign(nj, pinocchio::Motion::Zero());
    dA_.assign(nj, Eigen::Matrix<double, 6, 1>::Zero());
    P_.resize(nj);
    inertia_factor_.assign(nj, M3::Zero());
    inertia_seen_.assign(nj, Eigen::Matrix<double, 6, 1>::Constant(std::nan("")));  // (NaN: never equal)
  }

  // One control period from the state in the q, v arrays (the caller may have set it).
  bool advance(const double* tau_a, bool record) override {
    efforts_.hold(tau_a, tau_applied_.map());
    Map q = q_.map(), v = v_.map();
    bool ok = true;
    if (!(fresh_ && q == q_out_ && v == v_out_)) ok = start(q, v);  // a state set from outside
    for (int s = 0; s < substeps_ && ok; ++s) {
      ok = accelerate();
      if (ok && record && s == 0) record_pose();
      if (ok) ok = integrate();
    }
    fresh_ = ok;
    if (!ok) {  // a non-finite state, a closure that no longer solves: the caller reports the divergence
      q = qt_;
      v.setConstant(std::nan(""));
      return false;
    }
    why_.clear();  // (a recovered re-partition may have left a reason)
    q = q_out_ = qt_;
    v = v_out_ = vt_;
    return within_speed(v, v_max_);
  }

  // The tree acceleration a (nv) at the consistent state (q, v) under actuator efforts tau_a (saturated,
  // friction included; they stay held), for the tests. Raises where the closure does not solve.
  void tree_acceleration(bp::object q_in, bp::object v_in, bp::object tau_in, bp::object a_out) {
    Input q(q_in, m_.nq, "q"), v(v_in, m_.nv, "v"), tau(tau_in, efforts_.n_act(), "tau_a");
    Buffer a(a_out, m_.nv, "a", true);
    fresh_ = false;
    efforts_.hold((*tau).data(), tau_applied_.map());
    if (!start(*q, *v) || !accelerate()) throw std::runtime_error("generic plant: " + why_);
    a.map() = W_ * nud_ + a0_;
  }

  // Mean wall time [s] of one integration step (acceleration, update, Newton, the next motion) called
  // from C++ with zero efforts, each from the current state: the plant's floor.
  double bare_step_seconds(int repeat) {
    Map q = q_.map(), v = v_.map();
    fresh_ = false;
    tau_applied_.map().setZero();
    efforts_.hold(tau_applied_.map().data(), tau_applied_.map());
    if (!start(q, v)) throw std::runtime_error("bare_step_seconds: " + why_);
    const Vector q0 = qt_, nu0 = nu_;
    const auto t0 = std::chrono::steady_clock::now();
    bool ok = true;
    for (int i = 0; i < repeat && ok; ++i) {
      qt_ = q0;
      nu_ = nu0;
      ok = accelerate() && integrate();
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeat;
    fresh_ = false;
    if (!ok) throw std::runtime_error("bare_step_seconds: " + why_);
    return t;
  }

  // The independent velocity indices (the state's nu) and how often the partition was chosen.
  bp::list independent() const {
    bp::list out;
    for (int c : ind_) out.append(c);
    return out;
  }
  int partitions() const { return partitions_; }  // since the state was last set
  bp::list block_sizes() const {
    bp::list out;
    for (const auto& B : blocks_) out.append(B.cols.size());
    return out;
  }
  double max_residual() const { return r_.size() ? r_.cwiseAbs().maxCoeff() : 0.0; }
  std::string failure() const { return why_; }
  // Kane's sums (the default where every joint's subspace is fixed in its body) or crba and rnea.
  void set_kane(bool on) {
    if (on && !kane_possible_) throw std::invalid_argument("generic plant: a joint's motion subspace moves in its body");
    kane_ = on;
    fresh_ = false;
  }
  bool kane() const { return kane_; }

 private:
  // --- kinematics ---------------------------------------------------------------------------------
  // Anchor k's world placement (1 or 2) of closure ci at the placements in d_.oMi (the world's: its own).
  pinocchio::SE3 anchor(const ClosureIndex& ci, int side) const {
    const int j = side == 1 ? ci.c.joint1 : ci.c.joint2;
    const pinocchio::SE3& P = side == 1 ? ci.c.placement1 : ci.c.placement2;
    return j == 0 ? P : d_.oMi[j] * P;
  }

  // r_ (n_rows) at the placements in d_.oMi and at qt_: a point's p2 - p1 (world) [m]; a weld's adds
  // R1 log3(R1^T R2) [rad]; a masked point keeps n_k . (p2 - p1) for its axes k (n_k = R1 e_k, anchor 1's
  // axis in the world frame) [m]; a coupling's (q_j - o0) - P(q_w - o1) [rad or m].
  void residual() {
    for (const auto& ci : closures_) {
      const pinocchio::SE3 M1 = anchor(ci, 1), M2 = anchor(ci, 2);
      const V3 d = M2.translation() - M1.translation();
      if (!ci.c.mask.empty()) {
        for (int k = 0; k < ci.n; ++k) r_[ci.row0 + k] = M1.rotation().col(ci.c.mask[k]).dot(d);
        continue;
      }
      r_.segment<3>(ci.row0) = d;
      if (ci.c.rows == 6)
        r_.segment<3>(ci.row0 + 3) = M1.rotation() * pinocchio::log3(M1.rotation().transpose() * M2.rotation());
    }
    for (std::size_t k = 0; k < couplings_.size(); ++k) {
      const Coupling& c = couplings_[k];
      double p, dp, ddp;
      c.polynomial(c.iq_with >= 0 ? qt_[c.iq_with] - c.origin1 : 0.0, p, dp, ddp);
      r_[coupling_row0_ + static_cast<int>(k)] = qt_[c.iq] - c.origin0 - p;
    }
  }

  // J_ (n_rows x nv) = d r / d v at the placements in d_.oMi: point velocities v - p x w and angular
  // velocities w of the world Jacobian's columns (computeJointJacobians from oMi); a masked row
  // n^T (J_p2 - J_p1) + (n x d)^T J_w1 (n turns with body 1: d/dt n = w1 x n); a coupling's e_j - P' e_w.
  void jacobian() {
    pinocchio::computeJointJacobians(m_, d_);
    for (const auto& ci : closures_) {
      for (int c : ci.cols) J_.block(ci.row0, c, ci.n, 1).setZero();
      const pinocchio::SE3 M1 = anchor(ci, 1);
      const V3 p1 = M1.translation(), p2 = anchor(ci, 2).translation();
      const bool masked = !ci.c.mask.empty();
      Eigen::Matrix<double, 3, 3> N, Nd;  // a masked point's kept axes n_k and n_k x d as columns
      if (masked)
        for (int k = 0; k < ci.n; ++k) {
          N.col(k) = M1.rotation().col(ci.c.mask[k]);
          Nd.col(k) = N.col(k).cross(p2 - p1);
        }
      for (int side = 0; side < 2; ++side) {
        const double s = side ? 1.0 : -1.0;
        const V3& p = side ? p2 : p1;
        for (int c : side ? ci.cols2 : ci.cols1) {
          const V3 lin = d_.J.col(c).head<3>(), ang = d_.J.col(c).tail<3>();
          const V3 point = s * (lin - p.cross(ang));
          if (masked) {
            for (int k = 0; k < ci.n; ++k)
              J_(ci.row0 + k, c) += N.col(k).dot(point) + (side ? 0.0 : Nd.col(k).dot(ang));
            continue;
          }
          J_.block<3, 1>(ci.row0, c) += point;
          if (ci.c.rows == 6) J_.block<3, 1>(ci.row0 + 3, c) += s * ang;
        }
      }
    }
    for (std::size_t k = 0; k < couplings_.size(); ++k) {
      const Coupling& c = couplings_[k];
      const int row = coupling_row0_ + static_cast<int>(k);
      J_.row(row).setZero();
      J_(row, c.iv) = 1.0;
      if (c.iv_with >= 0) {
        double p, dp, ddp;
        c.polynomial(qt_[c.iq_with] - c.origin1, p, dp, ddp);
        J_(row, c.iv_with) -= dp;
      }
    }
  }

  // gamma_ = J_c_dot v from the two ends' motions at nu_dot = 0 (end(joint, placement) -> EndMotion, world):
  // a point's a2 - a1, a weld's alpha2 - alpha1 too; a masked row, d^2/dt^2 of n . d less n . (its
  // accelerations' share), n . (a2 - a1) + 2 (w1 x n) . (v2 - v1) + (alpha1 x n + w1 x (w1 x n)) . d;
  // a coupling's -P'' v_w^2.
  template <class End>
  void stack_drift(const End& end) {
    for (const auto& ci : closures_) {
      const EndMotion e1 = end(ci.c.joint1, ci.c.placement1), e2 = end(ci.c.joint2, ci.c.placement2);
      if (!ci.c.mask.empty()) {
        const V3 d = e2.p - e1.p, dv = e2.vel - e1.vel, da = e2.acc - e1.acc;
        for (int k = 0; k < ci.n; ++k) {
          const V3 n = e1.R.col(ci.c.mask[k]), wn = e1.w.cross(n);
          gamma_[ci.row0 + k] = n.dot(da) + 2.0 * wn.dot(dv) + (e1.alpha.cross(n) + e1.w.cross(wn)).dot(d);
        }
        continue;
      }
      gamma_.segment<3>(ci.row0) = e2.acc - e1.acc;
      if (ci.c.rows == 6) gamma_.segment<3>(ci.row0 + 3) = e2.alpha - e1.alpha;
    }
    for (std::size_t k = 0; k < couplings_.size(); ++k) {
      const Coupling& c = couplings_[k];
      double p = 0.0, dp = 0.0, ddp = 0.0;
      if (c.iv_with >= 0) c.polynomial(qt_[c.iq_with] - c.origin1, p, dp, ddp);
      gamma_[coupling_row0_ + static_cast<int>(k)] = c.iv_with >= 0 ? -ddp * vt_[c.iv_with] * vt_[c.iv_with] : 0.0;
    }
  }

  // A world-fixed end (joint 0): its placement, no motion.
  static EndMotion fixed_end(const pinocchio::SE3& P) {
    EndMotion e;
    e.p = P.translation();
    e.R = P.rotation();
    e.vel.setZero();
    e.acc.setZero();
    e.w.setZero();
    e.alpha.setZero();
    return e;
  }

  // gamma_ = J_c_dot v (world) from the bias accelerations of rnea(q, v, 0) (a_gf less gravity).
  void drift() {
    const pinocchio::Motion g(m_.gravity.linear(), V3::Zero());
    auto end = [&](int joint, const pinocchio::SE3& P) {
      if (joint == 0) return fixed_end(P);
      const pinocchio::SE3& oMi = d_.oMi[joint];
      const pinocchio::Motion& vl = d_.v[joint];
      const pinocchio::Motion al = d_.a_gf[joint] + oMi.actInv(g);
      const V3 w = vl.angular(), r = P.translation();
      const V3 a_local = al.linear() + w.cross(vl.linear()) + al.angular().cross(r) + w.cross(w.cross(r));
      EndMotion e;
      e.p = oMi.act(r);
      e.R = oMi.rotation() * P.rotation();
      e.vel = oMi.rotation() * (vl.linear() + w.cross(r));
      e.acc = oMi.rotation() * a_local;
      e.w = oMi.rotation() * w;
      e.alpha = oMi.rotation() * al.angular();
      return e;
    };
    stack_drift(end);
  }

  // --- the partition --------------------------------------------------------------------------------
  // Column pivoting by modified Gram-Schmidt on M's columns: `count` pivots (count < 0: as many as M's
  // rank, until no column left has a residual above RANK_TOL of the largest column norm). With
  // `priority`, the next pivot is the lowest priority class, then the largest residual, among the columns
  // whose residual is >= ACCEPT of their own norm (else the most independent one); without, the largest
  // residual. Fewer than `count` pivots: M lost rank.
  static std::vector<int> pivots(const Matrix& M, int count, const std::vector<int>* priority) {
    const Eigen::Index n = M.cols();
    Matrix R = M;
    const Vector n0 = M.colwise().norm();
    const double scale = n0.size() ? n0.maxCoeff() : 0.0;
    std::vector<char> taken(static_cast<std::size_t>(n), 0);
    std::vector<int> out;
    while (count < 0 || static_cast<int>(out.size()) < count) {
      int best = -1;
      double best_res = 0.0;
      if (priority != nullptr) {
        for (Eigen::Index c = 0; c < n; ++c) {
          if (taken[c] || !(n0[c] > 1e-12 * scale)) continue;
          const double res = R.col(c).norm();
          if (res < ACCEPT * n0[c] || !(res > RANK_TOL * scale)) continue;
          const int pc = (*priority)[c];
          if (best < 0 || pc < (*priority)[best] || (pc == (*priority)[best] && res > best_res)) {
            best = static_cast<int>(c);
            best_res = res;
          }
        }
      }
      if (best < 0) {  // none well apart from those taken (or no priority): the most independent one
        double best_key = 0.0;
        for (Eigen::Index c = 0; c < n; ++c) {
          if (taken[c] || !(n0[c] > 1e-12 * scale)) continue;
          const double res = R.col(c).norm();
          const double key = priority != nullptr ? res / n0[c] : res;
          if (res > RANK_TOL * scale && key > best_key) {
            best = static_cast<int>(c);
            best_key = key;
          }
        }
      }
      if (best < 0) break;
      taken[best] = 1;
      out.push_back(best);
      const Vector u = R.col(best) / R.col(best).norm();
      for (Eigen::Index c = 0; c < n; ++c)
        if (!taken[c]) R.col(c) -= u * u.dot(R.col(c));
    }
    return out;
  }

  // Choose dep, ind, the rows and the blocks at the Jacobian in J_ (the rank is found the first time and
  // then held: a holonomic closure keeps it); false (why_) when J_c has no full set of dependent columns.
  bool choose_partition() {
    const Eigen::Index nv = m_.nv;
    dep_ = pivots(J_, rank_, &priority_);
    if (rank_ < 0) rank_ = static_cast<int>(dep_.size());
    if (static_cast<int>(dep_.size()) < rank_) {
      why_ = "the closure Jacobian lost rank (" + std::to_string(dep_.size()) + " of " + std::to_string(rank_) +
             " independent rows): a singular configuration";
      return false;
    }
    std::vector<char> taken(static_cast<std::size_t>(nv), 0);
    for (int c : dep_) taken[c] = 1;
    ind_.clear();
    for (Eigen::Index c = 0; c < nv; ++c)
      if (!taken[c]) ind_.push_back(static_cast<int>(c));
    // the rows: the pivots of J_c[:, dep]^T
    std::vector<int> rows;
    if (rank_ > 0) {
      Matrix JdT(rank_, n_rows_);
      for (int k = 0; k < rank_; ++k) JdT.row(k) = J_.col(dep_[k]).transpose();
      rows = pivots(JdT, rank_, nullptr);
      if (static_cast<int>(rows.size()) < rank_) {
        why_ = "the dependent closure Jacobian is singular";
        return false;
      }
    }
    if (!blocks_from(rows)) return false;
    column_groups();
    W_.setZero(nv, static_cast<Eigen::Index>(ind_.size()));
    for (std::size_t k = 0; k < ind_.size(); ++k) W_(ind_[k], static_cast<Eigen::Index>(k)) = 1.0;
    nu_.resize(static_cast<Eigen::Index>(ind_.size()));
    nud_.setZero(static_cast<Eigen::Index>(ind_.size()));
    ++partitions_;
    if (!factor()) return false;
    for (auto& B : blocks_) B.conditioning0 = B.lu.conditioning;
    return true;
  }

  // The blocks of J_d = J_c[rows, dep]: a matching of rows to columns on the structural pattern, then
  // the strongly connected components of "column c needs column c'" (Tarjan's order: needed ones first).
  bool blocks_from(const std::vector<int>& rows) {
    const int n = rank_;
    std::vector<int> col_of_row(static_cast<std::size_t>(n), -1), row_of_col(static_cast<std::size_t>(n), -1);
    std::function<bool(int, std::vector<char>&)> augment = [&](int i, std::vector<char>& seen) {
      for (int k = 0; k < n; ++k) {
        if (!structural_[rows[i]][dep_[k]] || seen[k]) continue;
        seen[k] = 1;
        if (row_of_col[k] < 0 || augment(row_of_col[k], seen)) {
          row_of_col[k] = i;
          col_of_row[i] = k;
          return true;
        }
      }
      return false;
    };
    for (int i = 0; i < n; ++i) {
      std::vector<char> seen(static_cast<std::size_t>(n), 0);
      if (!augment(i, seen)) {  // an invertible J_d has a perfect structural matching
        why_ = "the dependent closure Jacobian is structurally singular";
        return false;
      }
    }
    std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0), stack;
    std::vector<char> on(static_cast<std::size_t>(n), 0);
    int counter = 0;
    blocks_.clear();
    std::function<void(int)> visit = [&](int k) {
      index[k] = low[k] = counter++;
      stack.push_back(k);
      on[k] = 1;
      const int i = row_of_col[k];
      for (int k2 = 0; k2 < n; ++k2) {
        if (k2 == k || !structural_[rows[i]][dep_[k2]]) continue;
        if (index[k2] < 0) {
          visit(k2);
          low[k] = std::min(low[k], low[k2]);
        } else if (on[k2]) {
          low[k] = std::min(low[k], index[k2]);
        }
      }
      if (low[k] == index[k]) {
        Block B;
        int k2;
        do {
          k2 = stack.back();
          stack.pop_back();
          on[k2] = 0;
          B.cols.push_back(dep_[k2]);
          B.rows.push_back(rows[row_of_col[k2]]);
        } while (k2 != k);
        blocks_.push_back(std::move(B));
      }
    };
    for (int k = 0; k < n; ++k)
      if (index[k] < 0) visit(k);
    std::vector<char> is_dep(static_cast<std::size_t>(m_.nv), 0);
    for (int c : dep_) is_dep[c] = 1;
    for (auto& B : blocks_) {
      std::vector<char> mine(static_cast<std::size_t>(m_.nv), 0);
      for (int c : B.cols) mine[c] = 1;
      for (Eigen::Index c = 0; c < m_.nv; ++c) {
        if (!is_dep[c] || mine[c]) continue;
        for (int r : B.rows)
          if (structural_[r][c]) {
            B.up.push_back(static_cast<int>(c));
            break;
          }
      }
      const auto nb = static_cast<Eigen::Index>(B.cols.size());
      B.lu.lu.resize(nb, nb);
      B.rhs.resize(nb, static_cast<Eigen::Index>(ind_.size()));
      B.rhs1.resize(nb);
    }
    return true;
  }

  // groups_ and group_of_joint_ from the structural pattern of W: W[ind] = I; a block's dependent rows
  // are non-zero where its closure rows' independent columns are, and its earlier blocks' (velocity_map's
  // order); a body's partial twist where its support's rows of W are (so a parent's columns are its
  // child's). Exact zeros: J_c is zero off its closures' supports and the block solves keep them.
  void column_groups() {
    const auto ni = ind_.size(), nv = static_cast<std::size_t>(m_.nv), nj = static_cast<std::size_t>(m_.njoints);
    std::vector<std::vector<char>> wpat(nv, std::vector<char>(ni, 0));
    for (std::size_t k = 0; k < ni; ++k) wpat[static_cast<std::size_t>(ind_[k])][k] = 1;
    for (const auto& B : blocks_) {
      std::vector<char> pat(ni, 0);
      for (int r : B.rows)
        for (std::size_t k = 0; k < ni; ++k) pat[k] |= structural_[r][ind_[k]];
      for (int c : B.up)
        for (std::size_t k = 0; k < ni; ++k) pat[k] |= wpat[static_cast<std::size_t>(c)][k];
      for (int c : B.cols) wpat[static_cast<std::size_t>(c)] = pat;
    }
    for (auto& P : P_) P.setZero(6, static_cast<Eigen::Index>(ni));  // kane_sums writes a group's columns only
    std::vector<std::vector<char>> body(nj, std::vector<char>(ni, 0));
    std::vector<std::vector<char>> seen;  // each group's pattern
    groups_.clear();
    group_of_joint_.assign(nj, -1);
    for (std::size_t i = 1; i < nj; ++i) {
      body[i] = body[m_.parents[i]];
      const int iv = m_.joints[i].idx_v(), n = m_.joints[i].nv();
      for (int c = iv; c < iv + n; ++c)
        for (std::size_t k = 0; k < ni; ++k) body[i][k] |= wpat[static_cast<std::size_t>(c)][k];
      if (std::find(body[i].begin(), body[i].end(), 1) == body[i].end()) continue;  // moves with no column
      const auto at = std::find(seen.begin(), seen.end(), body[i]);
      int g = static_cast<int>(at - seen.begin());
      if (at == seen.end()) {
        seen.push_back(body[i]);
        groups_.emplace_back();
        for (std::size_t k = 0; k < ni; ++k)
          if (body[i][k]) groups_.back().cols.push_back(static_cast<int>(k));
      }
      group_of_joint_[i] = g;
      groups_[static_cast<std::size_t>(g)].capacity += 6 + n;  // the body, its joint's armature rows
    }
  }

  // LU of every block at J_; false when one is singular.
  bool factor() {
    min_conditioning_ratio_ = std::numeric_limits<double>::infinity();
    for (auto& B : blocks_) {
      const auto nb = static_cast<Eigen::Index>(B.cols.size());
      for (Eigen::Index i = 0; i < nb; ++i)
        for (Eigen::Index k = 0; k < nb; ++k) B.lu.lu(i, k) = J_(B.rows[i], B.cols[k]);
      if (!B.lu.compute() || !(B.lu.conditioning > 1e-13)) {
        why_ = "the joints that follow closures " + closure_names(B.rows) +
               " are at a singularity (their block of the closure Jacobian is singular): a leg at its "
               "singularity, or a pose outside the reach";
        return false;
      }
      min_conditioning_ratio_ = std::min(min_conditioning_ratio_, B.lu.conditioning / B.conditioning0);
    }
    return true;
  }

  // x[dep] = -J_d^-1 (y[rows] + J_c[rows, earlier dep] x[earlier dep]), block by block in order;
  // x (nv) keeps its ind entries (zero), y (n_rows).
  void solve_dependent(Vector& x, const Vector& y) {
    for (auto& B : blocks_) {
      const auto nb = static_cast<Eigen::Index>(B.cols.size());
      for (Eigen::Index i = 0; i < nb; ++i) {
        const int r = B.rows[i];
        double acc = y[r];
        for (int c : B.up) acc += J_(r, c) * x[c];
        B.rhs1[i] = acc;
      }
      B.lu.solve(B.rhs1);
      for (Eigen::Index k = 0; k < nb; ++k) x[B.cols[k]] = -B.rhs1[k];
    }
  }

  // W_[dep] = -J_d^-1 (J_c[rows, ind] + J_c[rows, earlier dep] W_[earlier dep]); W_[ind] = I.
  void velocity_map() {
    const auto ni = static_cast<Eigen::Index>(ind_.size());
    for (auto& B : blocks_) {
      const auto nb = static_cast<Eigen::Index>(B.cols.size());
      for (Eigen::Index i = 0; i < nb; ++i) {
        const int r = B.rows[i];
        for (Eigen::Index k = 0; k < ni; ++k) B.rhs(i, k) = J_(r, ind_[static_cast<std::size_t>(k)]);
        for (int c : B.up) B.rhs.row(i) += J_(r, c) * W_.row(c);
      }
      B.lu.solve(B.rhs);
      for (Eigen::Index k = 0; k < nb; ++k) W_.row(B.cols[k]) = -B.rhs.row(k);
    }
  }

  // --- the motion ---------------------------------------------------------------------------------
  // Newton on the closure over the dependent columns from qt_ (oMi of the solution left in d_).
  bool settle() {
    for (int it = 0; it < 30; ++it) {
      pinocchio::forwardKinematics(m_, d_, qt_);
      residual();
      const double err = r_.size() ? r_.cwiseAbs().maxCoeff() : 0.0;
      if (!(err == err)) break;
      if (err <= tol_) return true;
      if (it >= 3) {  // the last factorisation no longer contracts fast: a fresh one
        jacobian();
        if (!factor()) return false;
      }
      dq_.setZero();
      solve_dependent(dq_, r_);
      pinocchio::integrate(m_, qt_, dq_, qnext_);
      qt_.swap(qnext_);
    }
    Eigen::Index worst = 0;
    if (r_.size()) r_.cwiseAbs().maxCoeff(&worst);
    char residual[32];
    std::snprintf(residual, sizeof residual, "%.3g", r_.size() ? r_.cwiseAbs().maxCoeff() : 0.0);
    why_ = "the closure does not solve here (Newton on the dependent joints failed; worst closure " +
           closure_names({static_cast<int>(worst)}) + ", residual " + residual + "): outside the reach, or singular";
    return false;
  }

  // The names of the closures that rows belong to ('a', 'b').
  std::string closure_names(const std::vector<int>& rows) const {
    std::vector<std::string> names;
    for (int r : rows)
      for (const auto& ci : closures_)
        if (r >= ci.row0 && r < ci.row0 + ci.n && std::find(names.begin(), names.end(), ci.c.name) == names.end())
          names.push_back(ci.c.name);
    for (int r : rows) {
      const int k = r - coupling_row0_;
      if (k >= 0 && k < static_cast<int>(couplings_.size()) &&
          std::find(names.begin(), names.end(), couplings_[k].name) == names.end())
        names.push_back(couplings_[k].name);
    }
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
    return out;
  }

  // At the solved qt_ (oMi in d_): J_c, the blocks (chosen again when degraded), W, v = W nu, b, a0.
  bool motion() {
    jacobian();
    if (!factor()) {  // stepped onto a singularity of the partition unwarned: nu from the predictor's v
      if (!choose_partition()) return false;
      for (std::size_t k = 0; k < ind_.size(); ++k) nu_[static_cast<Eigen::Index>(k)] = vt_[ind_[k]];
    } else if (min_conditioning_ratio_ < DEGRADE) {
      velocity_map();  // the current partition still holds here: read the velocity with its W at this q
      const Vector v_now = W_ * nu_;
      if (!choose_partition()) return false;
      for (std::size_t k = 0; k < ind_.size(); ++k) nu_[static_cast<Eigen::Index>(k)] = v_now[ind_[k]];
    }
    velocity_map();
    vt_.noalias() = W_ * nu_;
    if (kane_) {
      bias_world();
      drift_world();
    } else {
      pinocchio::rnea(m_, d_, qt_, vt_, zero_);
      b_ = d_.tau;
      drift();
    }
    a0_.setZero();
    solve_dependent(a0_, gamma_);
    if (!(vt_.allFinite() && a0_.allFinite())) {
      why_ = "a non-finite velocity or drift";
      return false;
    }
    return true;
  }

  // nud_ at the current motion: (W^T M W) nud = W^T (tau - b - M a0).
  bool accelerate() {
    efforts_.at(qt_, vt_, tau_);
    if (kane_) {
      kane_sums();
    } else {
      tree_sums();
    }
    llt_.compute(A_);
    nud_ = llt_.solve(rhs_);
    if (llt_.info() != Eigen::Success || !nud_.allFinite()) {
      why_ = "the reduced mass matrix W^T M W is not positive definite (a massless freedom)";
      return false;
    }
    return true;
  }

  // Every joint's world spatial velocity Vw_ and bias acceleration Aw_ at nu_dot = 0 (gravity as the
  // world's acceleration -g, as rnea's a_gf), from the world motion subspaces in d_.J: V_i = V_p + S_i v_i,
  // A_i = A_p + V_i x S_i v_i (S_i is fixed in body i: the joint kinds of kane_).
  void bias_world() {
    Vw_[0].setZero();
    Aw_[0] = -m_.gravity;
    for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(m_.njoints); ++i) {
      const int iv = m_.joints[i].idx_v(), n = m_.joints[i].nv();
      const pinocchio::Motion vJ(d_.J.middleCols(iv, n) * vt_.segment(iv, n));
      Vw_[i] = Vw_[m_.parents[i]] + vJ;
      Aw_[i] = Aw_[m_.parents[i]] + Vw_[i].cross(vJ);
    }
  }

  // gamma_ from Vw_, Aw_: classical point accelerations a_o + alpha x p + w x v_p, angular alpha (world).
  void drift_world() {
    auto end = [&](int joint, const pinocchio::SE3& P) {
      if (joint == 0) return fixed_end(P);
      const pinocchio::SE3 M = d_.oMi[joint] * P;
      const pinocchio::Motion& V = Vw_[joint];
      const pinocchio::Motion A = Aw_[joint] - Aw_[0];  // gravity out
      EndMotion e;
      e.p = M.translation();
      e.R = M.rotation();
      e.w = V.angular();
      e.vel = V.linear() + e.w.cross(e.p);
      e.acc = A.linear() + A.angular().cross(e.p) + e.w.cross(e.vel);
      e.alpha = A.angular();
      return e;
    };
    stack_drift(end);
  }

  // Kane's sums over the bodies with mass, in the world frame: partial twists P_i = P_p + S_i W_i (6 x n_i),
  // accelerations at nu_dot = 0 A_i + dA_i (dA_i = dA_p + S_i a0_i). At the centre of mass c the partial
  // velocities are Jv = P_lin - c x P_ang, and with the rotational inertia Ic = (R L)(R L)^T (L from the
  // body frame's eigen-decomposition, cached while the inertia is unchanged) the body's share of
  // A_ = sum m Jv^T Jv + Jw^T Ic Jw is G_b^T G_b, G_b = [sqrt(m) Jv; (R L)^T Jw]: A_ = G^T G with G
  // stacked over the bodies of each column group, on the group's columns (ColumnGroup), and
  //   rhs_ = W^T tau - sum Jv^T m a_c + Jw^T (Ic alpha + w x Ic w)   (= W^T (tau - rnea(q, v, a0))).
  // A joint's armature adds a row sqrt(arm) W_c to G and arm a0_c W_c^T to the sum. The inertias are read
  // every step (a payload edited in is seen).
  void kane_sums() {
    const Eigen::Index ni = W_.cols();
    rhs_.noalias() = W_.transpose() * tau_;
    dA_[0].setZero();
    for (auto& g : groups_) {
      g.G.resize(g.capacity, static_cast<Eigen::Index>(g.cols.size()));
      g.P.resize(6, static_cast<Eigen::Index>(g.cols.size()));
      g.rows = 0;
    }
    bool armature = false;
    for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(m_.njoints); ++i) {
      const int iv = m_.joints[i].idx_v(), n = m_.joints[i].nv();
      const auto S = d_.J.middleCols(iv, n);
      const auto parent = m_.parents[i];
      dA_[i] = dA_[parent] + S * a0_.segment(iv, n);
      const int gi = group_of_joint_[i];
      if (gi < 0) continue;  // moves with no column: no share of A_ or rhs_ (its P_ stays zero)
      ColumnGroup& g = groups_[static_cast<std::size_t>(gi)];
      // P_i = P_p + S_i W_i on the group's columns: off them both terms are zero (column_groups zeroed P_)
      if (n == 1) {
        const auto s = S.col(0);
        for (int c : g.cols) P_[i].col(c) = P_[parent].col(c) + s * W_(iv, c);
      } else {
        for (int c : g.cols) P_[i].col(c) = P_[parent].col(c) + S * W_.block(iv, c, n, 1);
      }
      for (int c = iv; c < iv + n; ++c) {  // rotor inertias, as crba and rnea add them: rows sqrt(arm) W_c
        const double arm = m_.armature[c];
        if (arm == 0.0) continue;
        const double root = std::sqrt(arm);
        for (std::size_t k = 0; k < g.cols.size(); ++k) g.G(g.rows, static_cast<Eigen::Index>(k)) = root * W_(c, g.cols[k]);
        ++g.rows;
        armature = true;
      }
      const pinocchio::Inertia& Y = m_.inertias[i];
      if (Y.mass() == 0.0 && Y.inertia().data().isZero(0)) continue;  // a massless link (a U joint's cross)
      const M3& R = d_.oMi[i].rotation();
      const V3 c = d_.oMi[i].translation() + R * Y.lever();
      if (!(inertia_seen_[i] == Y.inertia().data())) {  // the body frame's factor of its rotational inertia
        M3 V;
        V3 d;
        symmetric_eigen3(Y.inertia().matrix(), V, d);
        inertia_factor_[i] = V * d.cwiseMax(0.0).cwiseSqrt().asDiagonal();
        inertia_seen_[i] = Y.inertia().data();
      }
      const M3 RL = R * inertia_factor_[i];
      const M3 Ic = RL * RL.transpose();
      const double mass = Y.mass(), root = std::sqrt(std::max(mass, 0.0));
      const bool all = static_cast<Eigen::Index>(g.cols.size()) == ni;  // every column: no gather
      if (!all)
        for (std::size_t k = 0; k < g.cols.size(); ++k) g.P.col(static_cast<Eigen::Index>(k)) = P_[i].col(g.cols[k]);
      const Eigen::Matrix<double, 6, Eigen::Dynamic>& Pb = all ? P_[i] : g.P;
      auto Gv = g.G.middleRows(g.rows, 3);
      auto Gw = g.G.middleRows(g.rows + 3, 3);
      const M3 rcx = root * pinocchio::skew(c);
      Gv.noalias() = root * Pb.topRows<3>();
      Gv.noalias() -= rcx * Pb.bottomRows<3>();  // sqrt(m) (P_lin - c x P_ang)
      Gw.noalias() = RL.transpose() * Pb.bottomRows<3>();
      g.rows += 6;
      const pinocchio::Motion& V = Vw_[i];
      const Eigen::Matrix<double, 6, 1> acc = Aw_[i].toVector() + dA_[i];  // gravity in: a_gf
      const V3 w = V.angular(), alpha = acc.tail<3>();
      const V3 a_c = acc.head<3>() + alpha.cross(c) + w.cross(V.linear() - c.cross(w));
      const V3 torque = Ic * alpha + w.cross(Ic * w);
      Eigen::Matrix<double, 6, 1> wrench;  // Jv^T f + Jw^T torque = P^T [f; torque + c x f]
      wrench.head<3>() = mass * a_c;
      wrench.tail<3>() = torque + c.cross(wrench.head<3>());
      for (int c : g.cols) rhs_[c] -= P_[i].col(c).dot(wrench);
    }
    if (armature) rhs_.noalias() -= W_.transpose() * m_.armature.cwiseProduct(a0_);
    // A_ = sum over the groups of G^T G on their columns, by columns' dot products: for the few columns of
    // nu they beat the blocked product's packing
    A_.setZero(ni, ni);
    for (const auto& g : groups_) {
      const auto Gt = g.G.topRows(g.rows);
      const auto nc = static_cast<Eigen::Index>(g.cols.size());
      for (Eigen::Index a = 0; a < nc; ++a)
        for (Eigen::Index b = 0; b <= a; ++b) {
          const double x = Gt.col(a).dot(Gt.col(b));
          A_(g.cols[a], g.cols[b]) += x;
          if (a != b) A_(g.cols[b], g.cols[a]) += x;
        }
    }
  }

  // The same from crba's upper triangle and rnea (joint kinds whose motion subspace moves in their body).
  void tree_sums() {
    joint_inertia_upper(m_, d_, qt_);
    const Eigen::Index nv = m_.nv, ni = W_.cols();
    MW_.setZero(nv, ni);
    Ma0_.setZero(nv);
    for (Eigen::Index k = 0; k < nv; ++k) {
      const Eigen::Index end = k + d_.nvSubtree_fromRow[static_cast<std::size_t>(k)];
      MW_.row(k) += d_.M(k, k) * W_.row(k);
      Ma0_[k] += d_.M(k, k) * a0_[k];
      for (Eigen::Index c = k + 1; c < end; ++c) {
        const double mkc = d_.M(k, c);
        MW_.row(k) += mkc * W_.row(c);
        MW_.row(c) += mkc * W_.row(k);
        Ma0_[k] += mkc * a0_[c];
        Ma0_[c] += mkc * a0_[k];
      }
    }
    A_.noalias() = W_.transpose() * MW_;
    tau_ -= b_ + Ma0_;
    rhs_.noalias() = W_.transpose() * tau_;
  }

  // nu += h nud, q moves with W nu, the closure solved again, the motion there.
  bool integrate() {
    nu_ += h_ * nud_;
    vt_.noalias() = W_ * nu_;
    dq_.noalias() = h_ * vt_;
    pinocchio::integrate(m_, qt_, dq_, qnext_);
    qt_.swap(qnext_);
    return settle() && motion();
  }

  // From the tree state (q, v): solve the closure, choose the partition, nu = v[ind], the motion.
  template <class Q, class V>
  bool start(const Q& q, const V& v) {
    qt_ = q;
    pinocchio::forwardKinematics(m_, d_, qt_);
    jacobian();
    rank_ = -1;
    if (!choose_partition()) return false;
    if (!settle()) return false;
    jacobian();
    if (!choose_partition()) return false;
    partitions_ = 1;
    for (std::size_t k = 0; k < ind_.size(); ++k) nu_[static_cast<Eigen::Index>(k)] = v[ind_[k]];
    return motion();
  }

  void record_pose() {
    const auto& f = m_.frames[static_cast<std::size_t>(frame_id_)];  // oMi: settle's, at qt_ (rnea, crba keep it)
    const pinocchio::SE3 M = d_.oMi[f.parentJoint] * f.placement;
    Map pose = frame_pose_.map();
    pose.head<3>() = M.translation();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) pose[3 + 3 * r + c] = M.rotation()(r, c);
  }

  bp::object model_obj_;  // keeps the Model alive
  const Model& m_;
  pinocchio::Data d_;
  double h_;
  int substeps_, frame_id_;
  double v_max_, tol_;
  std::vector<ClosureIndex> closures_;
  std::vector<Coupling> couplings_;
  int coupling_row0_ = 0;  // the couplings' rows follow the closures'
  int n_rows_ = 0, rank_ = -1, partitions_ = 0;
  std::vector<int> priority_, dep_, ind_;
  std::vector<std::vector<char>> structural_;
  std::vector<Block> blocks_;
  double min_conditioning_ratio_ = 1.0;
  Matrix J_, A_;
  RowMatrix W_, MW_;
  Vector r_, gamma_, zero_, qt_, qnext_, vt_, nu_, nud_, a0_, tau_, b_, Ma0_, rhs_, dq_;
  Eigen::LLT<Matrix> llt_;
  bool kane_ = true;  // every joint's motion subspace fixed in its body: Kane's sums, else crba and rnea
  bool kane_possible_ = true;
  std::vector<pinocchio::Motion> Vw_, Aw_;
  std::vector<Eigen::Matrix<double, 6, 1>> dA_;
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> P_;
  std::vector<ColumnGroup> groups_;  // Kane's product by groups of columns (column_groups)
  std::vector<int> group_of_joint_;  // joint -> its body's group (-1: it moves with no column)
  std::vector<M3> inertia_factor_;  // per body: L with L L^T its rotational inertia (body frame)
  std::vector<Eigen::Matrix<double, 6, 1>> inertia_seen_;  // the inertia L was computed from
  Vector q_out_, v_out_;  // the state last written to q, v
  bool fresh_ = false;    // the motion members are those of (qt_, nu_)
  std::string why_;
};

}  // namespace

void export_generic_plant() {
  bp::class_<Closure>("Closure",
                      "One holonomic closure: rows 3 (the two frames' origins coincide) or 6 (the frames coincide), "
                      "joint ids and the frames' placements in their joints; axes (a point only): the kept axes of "
                      "the first frame, 'xy' (a masked point: the origins coincide along them), '' every row.",
                      bp::init<int, int, pinocchio::SE3, int, pinocchio::SE3, std::string, bp::optional<std::string>>(
                          (bp::arg("rows"), "joint1", "placement1", "joint2", "placement2", "name", "axes")))
      .def_readonly("name", &Closure::name)
      .def_readonly("rows", &Closure::rows)
      .def_readonly("axes", &Closure::axes)
      .def_readonly("joint1", &Closure::joint1)
      .def_readonly("joint2", &Closure::joint2);
  bp::class_<Coupling>("Coupling",
                       "One joint coupling row (q[iq] - origin0) - sum_k polycoef[k] (q[iq_with] - origin1)^k [rad or m] "
                       "of 1-DOF joints (iq_with = iv_with = -1: the joint alone), as robot.Coupling.",
                       bp::init<int, int, int, int, bp::object, double, double, std::string>(
                           (bp::arg("iq"), "iv", "iq_with", "iv_with", "polycoef", "origin0", "origin1", "name")))
      .def_readonly("name", &Coupling::name)
      .def_readonly("iv", &Coupling::iv)
      .def_readonly("iv_with", &Coupling::iv_with);
  bp::class_<GenericPlant, bp::bases<EffortStepper>, boost::noncopyable>(
      "GenericPlant", "Any tree with holonomic closures in reduced coordinates (see generic_plant.cpp).",
      bp::init<bp::object, bp::object, bp::object, bp::object, bp::object, bp::list, double, int, int, double, bp::list,
               bp::list, bp::list, double>((bp::arg("model"), "q", "v", "tau_applied", "frame_pose", "actuated_v", "h",
                                            "substeps", "frame_id", "v_max", "closures", "couplings", "priority", "tol")))
      .def("tree_acceleration", &GenericPlant::tree_acceleration, (bp::arg("q"), "v", "tau_a", "a_out"))
      .def("bare_step_seconds", &GenericPlant::bare_step_seconds, bp::arg("repeat"),
           "Mean wall time [s] of one integration step called from C++ at the current state.")
      .def("independent", &GenericPlant::independent, "The independent velocity indices of the current partition.")
      .def("partitions", &GenericPlant::partitions, "How many partitions the run has used since its state was set.")
      .def("block_sizes", &GenericPlant::block_sizes, "The sizes of J_d's diagonal blocks, in solving order.")
      .def("max_residual", &GenericPlant::max_residual, "max |r| of the closure at the last Newton solve [m, rad].")
      .def("failure", &GenericPlant::failure, "Why the last step failed ('' when none did).")
      .def("set_kane", &GenericPlant::set_kane, bp::arg("on"),
           "Reduced equations from Kane's sums in the world frame (default) or from crba and rnea.")
      .def("kane", &GenericPlant::kane);
}

}  // namespace parallel_dyn
