// The Gough-Stewart book model in C++, this case package's extension module `_gough_stewart` (built by
// parallel_dyn.native from ectc_native.py's registration): extended computed-torque control of the 6-UPS
// platform in control coordinates, the per-period work of the Python definitions (control_coordinates.py
// and parallel_dyn/controllers/extended_ctc.py), the same equations in the same order:
//
// - leg kinematics: IK (l, theta, phi of each leg from the platform pose x = [p; alpha, beta, gamma],
//   R = Rz(gamma) Ry(beta) Rx(alpha)), J_q (qd = J_q xd) and its time derivative;
// - the redundant direct kinematics F_c(q_c, x) = 0 by Gauss-Newton with backtracking on the cost;
// - the control-coordinate maps J_p = J_qc^+, T_q and derivatives;
// - the dynamic model tau_a = D qdd_c + C qd_c + G, the virtual-work projection of Pinocchio's tree
//   terms (crba, nonLinearEffects, computeGeneralizedGravity) of the caller's nominal Model;
// - the law tau = D (qdd_c,d + Kv (qd_c,d - qd_c) + Kp e) + C qd_c + G, e = wrap(q_c,d - q_c).
//
// Book ordering of the 18 joint coordinates: [l_1..6, theta_1..6, phi_1..6]; q_c selects some of them
// (the actuated l_1..6 always first). Linear algebra is Eigen's (LU for the square solves, normal
// equations for the pseudo-inverse of a full-column-rank J_qc), so results equal numpy's to rounding.
// Failures throw std::runtime_error whose message starts with the Python error class to raise
// ("ClosureError: ...", "SingularityError: ...").
#include "buffers.hpp"  // first: it includes Python.h (the core headers: parallel_dyn/native, -iquote)
#include "law.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "joint_inertia.hpp"

namespace parallel_dyn {
namespace {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
constexpr int N_LEGS = 6;
constexpr double PI = 3.141592653589793;  // numpy's pi

Mat3 rot(const double* psi) {
  const double ca = std::cos(psi[0]), sa = std::sin(psi[0]), cb = std::cos(psi[1]), sb = std::sin(psi[1]),
               cg = std::cos(psi[2]), sg = std::sin(psi[2]);
  Mat3 R;
  R << cg * cb, cg * sb * sa - sg * ca, sg * sa + cg * sb * ca, sg * cb, cg * ca + sg * sb * sa,
      sg * sb * ca - cg * sa, -sb, cb * sa, cb * ca;
  return R;
}

// omega = E psid
Mat3 E_of(const double* psi) {
  const double cb = std::cos(psi[1]), sb = std::sin(psi[1]), cg = std::cos(psi[2]), sg = std::sin(psi[2]);
  Mat3 E;
  E << cg * cb, -sg, 0.0, sg * cb, cg, 0.0, -sb, 0.0, 1.0;
  return E;
}

Mat3 Edot_of(const double* psi, const double* psid) {
  const double cb = std::cos(psi[1]), sb = std::sin(psi[1]), cg = std::cos(psi[2]), sg = std::sin(psi[2]);
  const double bd = psid[1], gd = psid[2];
  Mat3 Ed;
  Ed << -sg * cb * gd - cg * sb * bd, -cg * gd, 0.0, cg * cb * gd - sg * sb * bd, -sg * gd, 0.0, -cb * bd, 0.0, 0.0;
  return Ed;
}

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
  return S;
}

// Leg kinematics at a pose (control_coordinates._legs_position / _legs_result).
struct Legs {
  Mat3 R, E;
  Eigen::Matrix<double, N_LEGS, 3> Rd;  // rows R d_i
  double l[N_LEGS], ct[N_LEGS], st[N_LEGS], cp[N_LEGS], sp[N_LEGS];
  Vec3 u[N_LEGS], ut[N_LEGS], up[N_LEGS];
  Mat3 Ainv[N_LEGS];
  Mat36 Ji[N_LEGS];
  Eigen::Matrix<double, 18, 1> q;  // book order
  Eigen::Matrix<double, 18, 6> Jq, Jqd;
};

class Hexapod {
 public:
  // a, d: base and platform joint points (6 x 3, row-major); the nominal Pinocchio model (held by
  // the caller) with the book coordinates at configuration indices iq, velocity indices iv (18 each,
  // book order) and the platform free flyer at iq_f (position, then quaternion x, y, z, w) / iv_f
  // (local linear, then angular velocity); idx: the control coordinates (book indices, ascending).
  Hexapod(bp::object model, bp::object a, bp::object d, bp::list iq, bp::list iv, int iq_f, int iv_f,
          bp::list idx, std::string name)
      : model_obj_(model), m_(bp::extract<const Model&>(model)()), data_(m_), iq_f_(iq_f), iv_f_(iv_f),
        name_(std::move(name)) {
    Buffer ab(a, 18, "a", false), db(d, 18, "d", false);
    for (int i = 0; i < N_LEGS; ++i)
      for (int c = 0; c < 3; ++c) {
        a_(i, c) = ab.map()[3 * i + c];
        d_(i, c) = db.map()[3 * i + c];
      }
    if (bp::len(iq) != 18 || bp::len(iv) != 18) throw std::invalid_argument("iq, iv: 18 book coordinates");
    for (int k = 0; k < 18; ++k) {
      iq_[k] = bp::extract<int>(iq[k]);
      iv_[k] = bp::extract<int>(iv[k]);
      if (iq_[k] < 0 || iq_[k] >= m_.nq || iv_[k] < 0 || iv_[k] >= m_.nv)
        throw std::invalid_argument("iq, iv: index outside the model");
    }
    if (iq_f < 0 || iq_f + 7 > m_.nq || iv_f < 0 || iv_f + 6 > m_.nv)
      throw std::invalid_argument("iq_f, iv_f: free flyer outside the model");
    bool in_c[18] = {false};
    for (long k = 0; k < bp::len(idx); ++k) {
      const int i = bp::extract<int>(idx[k]);
      if (i < 0 || i >= 18 || (k > 0 && i <= idx_.back()))
        throw std::invalid_argument("idx: ascending book indices 0..17");
      idx_.push_back(i);
      in_c[i] = true;
    }
    for (int i = 0; i < N_LEGS; ++i)
      if (!in_c[i]) throw std::invalid_argument("idx: the control coordinates include l_1..l_6");
    for (int i = 0; i < 18; ++i)
      if (!in_c[i]) passive_.push_back(i);
    nc_ = static_cast<Eigen::Index>(idx_.size());
  }

  Eigen::Index nc() const { return nc_; }
  const std::vector<int>& idx() const { return idx_; }

  // IK, J_q (and with xd, J_q_dot) at pose x.
  void legs(const double* x, const double* xd, Legs& s) const {
    s.R = rot(x + 3);
    s.E = E_of(x + 3);
    s.Rd = d_ * s.R.transpose();
    for (int i = 0; i < N_LEGS; ++i) {
      const Vec3 L = Vec3(x[0], x[1], x[2]) + s.Rd.row(i).transpose() - a_.row(i).transpose();
      const double l = std::sqrt(L.dot(L)), rho = std::hypot(L[0], L[1]);
      const double th = std::atan2(L[1], L[0]), ph = std::atan2(L[2], rho);
      const double ct = std::cos(th), st = std::sin(th), cp = std::cos(ph), sp = std::sin(ph);
      if (std::abs(cp) < 1e-9)
        throw std::runtime_error("SingularityError: leg " + std::to_string(i + 1) + ": cos(phi) = " +
                                 std::to_string(cp) + ", the leg is vertical (det J_q_i = 0)");
      s.l[i] = l, s.ct[i] = ct, s.st[i] = st, s.cp[i] = cp, s.sp[i] = sp;
      s.u[i] = Vec3(ct * cp, st * cp, sp);
      s.ut[i] = Vec3(-st * cp, ct * cp, 0.0);
      s.up[i] = Vec3(-ct * sp, -st * sp, cp);
      s.Ainv[i].row(0) = s.u[i].transpose();
      s.Ainv[i].row(1) = s.ut[i].transpose() / (l * cp * cp);
      s.Ainv[i].row(2) = s.up[i].transpose() / l;
      Mat36 Jx;
      Jx.leftCols<3>().setIdentity();
      Jx.rightCols<3>() = -skew(s.Rd.row(i).transpose()) * s.E;
      s.Ji[i] = s.Ainv[i] * Jx;
      s.q[i] = l, s.q[6 + i] = th, s.q[12 + i] = ph;
      for (int r = 0; r < 3; ++r) s.Jq.row(6 * r + i) = s.Ji[i].row(r);
    }
    if (xd == nullptr) return;
    const Eigen::Map<const Vec6> xdv(xd);
    const Mat3 Ed = Edot_of(x + 3, xd + 3);
    const Vec3 omega = s.E * Vec3(xd[3], xd[4], xd[5]);
    for (int i = 0; i < N_LEGS; ++i) {
      const Vec3 qd = s.Ji[i] * xdv;
      const double ld = qd[0], td = qd[1], pd = qd[2], l = s.l[i];
      const double ct = s.ct[i], st = s.st[i], cp = s.cp[i], sp = s.sp[i];
      const Vec3 utt(-ct * cp, -st * cp, 0.0), utp(st * sp, -ct * sp, 0.0);
      const Vec3 ud = s.ut[i] * td + s.up[i] * pd;
      const Vec3 udt = utt * td + utp * pd;
      const Vec3 udp = utp * td - s.u[i] * pd;
      Mat3 Ad;
      Ad.col(0) = ud;
      Ad.col(1) = ld * s.ut[i] + l * udt;
      Ad.col(2) = ld * s.up[i] + l * udp;
      const Vec3 Rdi = s.Rd.row(i).transpose();
      const Vec3 Rdd = omega.cross(Rdi);
      Mat36 Jxd = Mat36::Zero();
      Jxd.rightCols<3>() = -skew(Rdd) * s.E - skew(Rdi) * Ed;
      const Mat36 Jid = s.Ainv[i] * (Jxd - Ad * s.Ji[i]);
      for (int r = 0; r < 3; ++r) s.Jqd.row(6 * r + i) = Jid.row(r);
    }
  }

  // F_c(q_c, x) and dF_c/dx with the measured angles' trig in `trig` (see dkp).
  void dkp_residual(const double* x, const Eigen::Matrix<double, 18, 1>& qb, const double* trig, Vector& F,
                    Matrix* J) const {
    const Mat3 R = rot(x + 3), E = E_of(x + 3);
    const Eigen::Matrix<double, N_LEGS, 3> Rd = d_ * R.transpose();
    const double *st = trig, *ct = trig + 6, *sp = trig + 12, *cp = trig + 18;
    double Fb[18];
    Eigen::Matrix<double, 18, 3> W;
    for (int i = 0; i < N_LEGS; ++i) {
      const Vec3 L = Vec3(x[0], x[1], x[2]) + Rd.row(i).transpose() - a_.row(i).transpose();
      const double n = std::sqrt(L.dot(L)), rho = std::hypot(L[0], L[1]);
      Fb[i] = n - qb[i];
      Fb[6 + i] = L[0] * st[i] - L[1] * ct[i];
      Fb[12 + i] = rho * sp[i] - L[2] * cp[i];
      W.row(i) = L.transpose() / n;
      W.row(6 + i) << st[i], -ct[i], 0.0;
      W.row(12 + i) << L[0] * sp[i] / rho, L[1] * sp[i] / rho, -cp[i];
    }
    for (Eigen::Index k = 0; k < nc_; ++k) F[k] = Fb[idx_[k]];
    if (J == nullptr) return;
    for (Eigen::Index k = 0; k < nc_; ++k) {
      const int b = idx_[k];
      const Vec3 w = W.row(b).transpose();
      J->row(k).head<3>() = w.transpose();
      J->row(k).tail<3>() = Vec3(Rd.row(b % N_LEGS).transpose()).cross(w).transpose() * E;
    }
  }

  // Pose x minimising |F_c(q_c, x)| from x0 (control_coordinates.redundant_dkp: Gauss-Newton with
  // backtracking, converged when the step is below tol). x, F (n_c) written; returns the iterations.
  int dkp(const double* qc, const double* x0, double* x_out, Vector& F, double tol = 1e-11,
          int max_iter = 30) const {
    Eigen::Matrix<double, 18, 1> qb = Eigen::Matrix<double, 18, 1>::Zero();
    for (Eigen::Index k = 0; k < nc_; ++k) qb[idx_[k]] = qc[k];
    double trig[24];
    for (int i = 0; i < N_LEGS; ++i) {
      trig[i] = std::sin(qb[6 + i]), trig[6 + i] = std::cos(qb[6 + i]);
      trig[12 + i] = std::sin(qb[12 + i]), trig[18 + i] = std::cos(qb[12 + i]);
    }
    Vec6 x = Eigen::Map<const Vec6>(x0), xn, dx;
    F.resize(nc_);
    Vector Fn(nc_);
    Matrix J(nc_, 6), Jn(nc_, 6);
    dkp_residual(x.data(), qb, trig, F, &J);
    double cost = F.dot(F), cn = cost;
    for (int it = 1; it <= max_iter; ++it) {
      const Eigen::Matrix<double, 6, 6> A = J.transpose() * J;
      const Vec6 b = -(J.transpose() * F);
      Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(A);
      if (!lu.isInvertible()) throw std::runtime_error("SingularityError: redundant DKP (config " + name_ +
                                                       "): singular Jacobian");
      dx = lu.solve(b);
      if (dx.cwiseAbs().maxCoeff() <= tol) {
        x += dx;
        Eigen::Map<Vec6> xo(x_out);
        xo = x;
        dkp_residual(x.data(), qb, trig, F, nullptr);
        return it;
      }
      double step = 1.0;
      while (true) {
        xn = x + step * dx;
        dkp_residual(xn.data(), qb, trig, Fn, &Jn);
        cn = Fn.dot(Fn);
        if (cn <= cost || step < 1e-3) break;
        step *= 0.5;
      }
      x = xn, F = Fn, J = Jn, cost = cn;
    }
    throw std::runtime_error("ClosureError: redundant DKP (config " + name_ + ") did not converge in " +
                             std::to_string(max_iter) + " iterations: |F_c| = " + std::to_string(std::sqrt(cost)) +
                             " m, last step " + std::to_string(dx.cwiseAbs().maxCoeff()));
  }

  // The reference in control coordinates of a task reference (control_coordinates.reference).
  void reference(const double* x, const double* xd, const double* xdd, double* qcd, double* vcd, double* acd) {
    legs(x, xd, legs_);
    const Eigen::Map<const Vec6> xdv(xd), xddv(xdd);
    for (Eigen::Index k = 0; k < nc_; ++k) {
      const int b = idx_[k];
      qcd[k] = legs_.q[b];
      vcd[k] = legs_.Jq.row(b).dot(xdv);
      acd[k] = legs_.Jq.row(b).dot(xddv) + legs_.Jqd.row(b).dot(xdv);
    }
  }

  // D (6 x n_c), c, g (6) of eq 65 at the measured (q_c, qd_c), the DKP started at x0
  // (ControlCoordinateModel.evaluate); x, xd: the platform pose and velocity; F: the DKP residual.
  int evaluate(const double* qc, const double* qdc, const double* x0, RowMatrix& D, Vector& c, Vector& g,
               double* x, double* xd, Vector& F) {
    const int its = dkp(qc, x0, x, F);
    legs(x, nullptr, legs_);
    const Eigen::Map<const Vector> qdcv(qdc, nc_);
    // J_p = J_qa^-1 (n_c = 6) or J_qc^+ = (J_qc^T J_qc)^-1 J_qc^T (full column rank)
    Matrix Jqc(nc_, 6);
    for (Eigen::Index k = 0; k < nc_; ++k) Jqc.row(k) = legs_.Jq.row(idx_[k]);
    const Eigen::Matrix<double, 6, 6> Jqa = legs_.Jq.topRows<6>();
    const Eigen::Matrix<double, 6, 6> Jqa_inv = Jqa.partialPivLu().inverse();
    Matrix J_p = nc_ == N_LEGS ? Matrix(Jqa_inv)
                               : Matrix((Jqc.transpose() * Jqc).partialPivLu().solve(Jqc.transpose()));
    Eigen::Map<Vec6> xdv(xd);
    xdv = J_p * qdcv;
    legs(x, xd, legs_);  // J_q_dot at (x, xd) (the position part is recomputed identically)
    const Legs& s = legs_;
    // maps (eqs 35-42)
    Matrix T_q = Matrix::Zero(18, nc_), T_q_dot = Matrix::Zero(18, nc_), Jqcd(nc_, 6);
    for (Eigen::Index k = 0; k < nc_; ++k) {
      T_q(idx_[k], k) = 1.0;
      Jqcd.row(k) = s.Jqd.row(idx_[k]);
    }
    const Matrix J_p_dot = -J_p * Jqcd * J_p;
    for (int p : passive_) {
      T_q.row(p) = s.Jq.row(p) * J_p;
      T_q_dot.row(p) = s.Jqd.row(p) * J_p + s.Jq.row(p) * J_p_dot;
    }
    Eigen::Matrix<double, 18, 6> T = s.Jq * Jqa_inv;
    T.topRows<6>().setIdentity();
    // configuration: measured q_c, IK for the unmeasured passive joints, platform at x
    Eigen::Matrix<double, 18, 1> qb = s.q;
    for (Eigen::Index k = 0; k < nc_; ++k) qb[idx_[k]] = qc[k];
    Vector q = Vector::Zero(m_.nq);
    for (int k = 0; k < 18; ++k) q[iq_[k]] = qb[k];
    q.segment<3>(iq_f_) = Vec3(x[0], x[1], x[2]);
    q.segment<4>(iq_f_ + 3) = Eigen::Quaterniond(s.R).coeffs();
    Eigen::Matrix<double, 6, 6> B = Eigen::Matrix<double, 6, 6>::Zero();
    B.topLeftCorner<3, 3>() = s.R.transpose();
    B.bottomRightCorner<3, 3>() = s.R.transpose() * s.E;
    Matrix W = Matrix::Zero(m_.nv, nc_), G = Matrix::Zero(m_.nv, N_LEGS);
    for (int k = 0; k < 18; ++k) {
      W.row(iv_[k]) = T_q.row(k);
      G.row(iv_[k]) = T.row(k);
    }
    W.middleRows<6>(iv_f_) = B * J_p;
    G.middleRows<6>(iv_f_) = B * Jqa_inv;
    const Vector v = W * qdcv;
    // a0 = W_dot qd_c
    const Vector xdd0 = J_p_dot * qdcv;
    Vector a0 = Vector::Zero(m_.nv);
    const Vector tq = T_q_dot * qdcv;
    for (int k = 0; k < 18; ++k) a0[iv_[k]] = tq[k];
    const Vec3 vlin = s.R.transpose() * xdv.head<3>();
    const Vec3 wb = s.R.transpose() * (s.E * xdv.tail<3>());
    const Mat3 Ed = Edot_of(x + 3, xd + 3);
    a0.segment<3>(iv_f_) = s.R.transpose() * xdd0.head<3>() - wb.cross(vlin);
    a0.segment<3>(iv_f_ + 3) = s.R.transpose() * (s.E * xdd0.tail<3>() + Ed * xdv.tail<3>());
    joint_inertia_upper(m_, data_, q);
    data_.M.triangularView<Eigen::StrictlyLower>() = data_.M.transpose();  // crba fills the upper triangle
    const Vector grav = pinocchio::computeGeneralizedGravity(m_, data_, q);
    const Vector b = pinocchio::nonLinearEffects(m_, data_, q, v);
    const Matrix GT = G.transpose();
    D = GT * (data_.M * W);
    c = GT * (data_.M * a0 + b - grav);
    g = GT * grav;
    return its;
  }

 private:
  bp::object model_obj_;  // keeps the Model alive
  const Model& m_;
  Data data_;
  Eigen::Matrix<double, N_LEGS, 3> a_, d_;
  int iq_[18], iv_[18];
  int iq_f_, iv_f_;
  std::vector<int> idx_, passive_;
  Eigen::Index nc_ = 0;
  std::string name_;
  Legs legs_;
};

// Python-facing calls of Hexapod, writing into the caller's float64 arrays (for the tests against
// the Python definitions).
void py_legs(Hexapod& h, bp::object x, bp::object xd, bp::object q_out, bp::object Jq_out, bp::object Jqd_out) {
  Input xi(x, 6, "x"), xdi(xd, 6, "xd");
  Buffer qo(q_out, 18, "q", true), Jo(Jq_out, 108, "J_q", true), Jdo(Jqd_out, 108, "J_q_dot", true);
  Legs s;
  h.legs((*xi).data(), (*xdi).data(), s);
  qo.map() = s.q;
  Eigen::Map<Eigen::Matrix<double, 18, 6, Eigen::RowMajor>>(Jo.map().data()) = s.Jq;
  Eigen::Map<Eigen::Matrix<double, 18, 6, Eigen::RowMajor>>(Jdo.map().data()) = s.Jqd;
}

int py_dkp(Hexapod& h, bp::object qc, bp::object x0, bp::object x_out, bp::object F_out) {
  Input qi(qc, h.nc(), "q_c"), x0i(x0, 6, "x0");
  Buffer xo(x_out, 6, "x", true), Fo(F_out, h.nc(), "F", true);
  Vector F;
  const int its = h.dkp((*qi).data(), (*x0i).data(), xo.map().data(), F);
  Fo.map() = F;
  return its;
}

void py_reference(Hexapod& h, bp::object x, bp::object xd, bp::object xdd, bp::object qcd, bp::object vcd,
                  bp::object acd) {
  Input xi(x, 6, "x"), xdi(xd, 6, "xd"), xddi(xdd, 6, "xdd");
  Buffer q(qcd, h.nc(), "q_c,d", true), v(vcd, h.nc(), "qd_c,d", true), a(acd, h.nc(), "qdd_c,d", true);
  h.reference((*xi).data(), (*xdi).data(), (*xddi).data(), q.map().data(), v.map().data(), a.map().data());
}

int py_evaluate(Hexapod& h, bp::object qc, bp::object qdc, bp::object x0, bp::dict out) {
  Input qi(qc, h.nc(), "q_c"), vi(qdc, h.nc(), "qd_c"), x0i(x0, 6, "x0");
  Buffer D(out["D"], 6 * h.nc(), "D", true), c(out["c"], 6, "c", true), g(out["g"], 6, "g", true),
      x(out["x"], 6, "x", true), xd(out["xd"], 6, "xd", true), F(out["residual"], h.nc(), "residual", true);
  RowMatrix Dm;
  Vector cv, gv, Fv;
  const int its = h.evaluate((*qi).data(), (*vi).data(), (*x0i).data(), Dm, cv, gv, x.map().data(), xd.map().data(), Fv);
  Eigen::Map<RowMatrix>(D.map().data(), 6, h.nc()) = Dm;
  c.map() = cv, g.map() = gv, F.map() = Fv;
  return its;
}

// The extended CTC law (controllers/extended_ctc.py ExtendedCTC._compute) for the compiled closed
// loop: the reference in control coordinates from the task reference of period k (rows of ref_x,
// ref_xd, ref_xdd), the sensed passive joints read exactly from the plant state (q at sensed_q, v at
// sensed_v), the DKP started from the last estimate advanced by its velocity (first period: the
// reference pose). Writes the controller's signal arrays x_hat (6), dkp_residual (1), e_qc (n_c) and
// its output tau (6) in place.
class HexapodCTCLaw : public Law {
 public:
  HexapodCTCLaw(bp::object hexapod, bp::dict a, bp::list sensed_q, bp::list sensed_v, double dt)
      : hex_obj_(hexapod), h_(bp::extract<Hexapod&>(hexapod)()), nc_(h_.nc()), n_ref_(bp::len(a["ref_x"])),
        Kp_(read(a["Kp"], nc_ * nc_, "Kp")), Kv_(read(a["Kv"], nc_ * nc_, "Kv")),
        ref_x_(a["ref_x"], 6 * n_ref_, "ref_x", false), ref_xd_(a["ref_xd"], 6 * n_ref_, "ref_xd", false),
        ref_xdd_(a["ref_xdd"], 6 * n_ref_, "ref_xdd", false), x_hat_(a["x_hat"], 6, "x_hat", true),
        res_(a["dkp_residual"], 1, "dkp_residual", true), e_(a["e_qc"], nc_, "e_qc", true),
        tau_(a["tau"], 6, "tau", true), dt_(dt), qc_(nc_), vc_(nc_), qcd_(nc_), vcd_(nc_), acd_(nc_), acc_(nc_),
        c_(6), g_(6), F_(nc_) {
    if (bp::len(sensed_q) != nc_ - N_LEGS || bp::len(sensed_v) != nc_ - N_LEGS)
      throw std::invalid_argument("sensed_q, sensed_v: one index per sensed passive joint");
    for (long i = 0; i < bp::len(sensed_q); ++i) {
      sq_.push_back(bp::extract<int>(sensed_q[i]));
      sv_.push_back(bp::extract<int>(sensed_v[i]));
    }
    angle_.resize(nc_);
    for (Eigen::Index k = 0; k < nc_; ++k) angle_[k] = h_.idx()[k] >= N_LEGS;
  }

  Eigen::Index n() const override { return N_LEGS; }

  void observe(long k, const double* q, const double* v) override {
    if (k < 0 || k >= n_ref_) throw std::invalid_argument("period outside the task reference");
    k_ = k;
    for (size_t i = 0; i < sq_.size(); ++i) {
      qc_[N_LEGS + i] = q[sq_[i]];
      vc_[N_LEGS + i] = v[sv_[i]];
    }
  }

  const double* compute(double, const double* qa, const double* va, const double*, const double*, const double*,
                        const double*) override {
    for (int i = 0; i < N_LEGS; ++i) qc_[i] = qa[i], vc_[i] = va[i];
    const double *rx = ref_x_.map().data() + 6 * k_, *rxd = ref_xd_.map().data() + 6 * k_,
                 *rxdd = ref_xdd_.map().data() + 6 * k_;
    h_.reference(rx, rxd, rxdd, qcd_.data(), vcd_.data(), acd_.data());
    Vec6 x0;
    if (first_) x0 = Eigen::Map<const Vec6>(rx);
    else x0 = x_est_ + dt_ * xd_est_;
    h_.evaluate(qc_.data(), vc_.data(), x0.data(), D_, c_, g_, x_est_.data(), xd_est_.data(), F_);
    first_ = false;
    Eigen::Map<Vec6>(x_hat_.map().data()) = x_est_;
    res_.map()[0] = std::sqrt(F_.dot(F_));
    Map e = e_.map();
    for (Eigen::Index k = 0; k < nc_; ++k) {
      double ek = qcd_[k] - qc_[k];
      if (angle_[k]) {  // (e + pi) mod 2 pi - pi, the floor modulo of Python
        double r = std::fmod(ek + PI, 2 * PI);
        if (r < 0) r += 2 * PI;
        ek = r - PI;
      }
      e[k] = ek;
    }
    const Eigen::Map<const RowMatrix> Kp(Kp_.data(), nc_, nc_), Kv(Kv_.data(), nc_, nc_);
    acc_ = acd_ + Kv * (vcd_ - vc_) + Kp * e;
    Map tau = tau_.map();
    tau = D_ * acc_;
    tau += c_;
    tau += g_;
    return tau.data();
  }

 private:
  static Vector read(const bp::object& obj, Eigen::Index n, const char* what) {
    Buffer b(obj, n, what, false);
    return b.map();
  }
  bp::object hex_obj_;
  Hexapod& h_;
  Eigen::Index nc_, n_ref_;
  Vector Kp_, Kv_;
  Buffer ref_x_, ref_xd_, ref_xdd_, x_hat_, res_, e_, tau_;
  double dt_;
  std::vector<int> sq_, sv_;
  std::vector<bool> angle_;
  long k_ = 0;
  bool first_ = true;
  Vector qc_, vc_, qcd_, vcd_, acd_, acc_, c_, g_, F_;
  RowMatrix D_;
  Vec6 x_est_ = Vec6::Zero(), xd_est_ = Vec6::Zero();
};


}  // namespace

void export_book_model() {
  bp::class_<Hexapod, boost::noncopyable>(
      "Hexapod", "6-UPS leg kinematics, redundant DKP and the control-coordinate model (see book_model.cpp).",
      bp::init<bp::object, bp::object, bp::object, bp::list, bp::list, int, int, bp::list, std::string>(
          (bp::arg("model"), "a", "d", "iq", "iv", "iq_f", "iv_f", "idx", "name")))
      .def("legs", &py_legs, (bp::arg("x"), "xd", "q_out", "Jq_out", "Jqd_out"))
      .def("dkp", &py_dkp, (bp::arg("qc"), "x0", "x_out", "F_out"), "Redundant DKP; returns the iterations.")
      .def("reference", &py_reference, (bp::arg("x"), "xd", "xdd", "qcd_out", "vcd_out", "acd_out"))
      .def("evaluate", &py_evaluate, (bp::arg("qc"), "qdc", "x0", "out"),
           "D, c, g, x, xd, residual into the arrays of `out`; returns the DKP iterations.");
  bp::class_<HexapodCTCLaw, bp::bases<Law>, boost::noncopyable>(
      "HexapodCTCLaw", "The extended CTC law of a 6-UPS hexapod for the compiled loop (see book_model.cpp).",
      bp::init<bp::object, bp::dict, bp::list, bp::list, double>(
          (bp::arg("hexapod"), "arrays", "sensed_q", "sensed_v", "dt")));
}

}  // namespace parallel_dyn

// The Law base is the core module's class (loaded first; boost.python's registry is shared), so the
// compiled loop takes this module's laws.
BOOST_PYTHON_MODULE(_gough_stewart) { parallel_dyn::export_book_model(); }
