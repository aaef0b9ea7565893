// A platform on U-P-S legs (six of them, for one) as a plant in reduced coordinates: the platform is a
// free flyer on the world; each leg is a revolute joint on the world, a second revolute joint through
// the same point B (a U joint), a prismatic joint along the leg, and a spherical closure at a point of
// the prismatic axis on the platform.
//
// The state is the platform pose X = (p, quaternion) and its world twist nu = (p_dot, omega). Each leg's
// joints follow in closed form from its platform point S = p + R c: the length |S - B|, the second
// angle from a1 . Rot(a2, phi) a_p = a1 . d (the direction d = (S - B) / |S - B|, A cos phi + B sin phi = K,
// the branch nearest the last angle), the first angle as the rotation about a1 taking Rot(a2, phi) a_p
// to d. Velocities and the drift come from each leg's 3 x 3 Jacobian J (columns a1 x r, a2 x r, a_p,
// r = S - B): J [th_d; ph_d; l_d] = S_dot = p_dot + omega x R c, J [th_dd; ...] = S_ddot - gamma, gamma the
// leg's acceleration of S at zero joint accelerations. The free flyer's tree velocity is its twist in
// its own frame (R^T p_dot, R^T omega), whose derivative at nu_dot = 0 is (-(R^T omega) x (R^T p_dot), 0).
// Joints on the platform that no closure constrains (a serial arm: revolute or prismatic) are further
// coordinates of X and nu, integrated like the tree's (q+ = q + h v+). The reduced equations are
// reduced_plant.hpp's (Kane's form; with such joints, from crba and rnea); the pose moves as Pinocchio
// integrates a free flyer, M+ = M exp6(h v_local).

#include "reduced_plant.hpp"  // first: it includes Python.h

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

namespace parallel_dyn {
namespace {

using namespace reduced;

struct Leg {
  int joint;       // the first revolute joint (the second and the prismatic are the next two)
  int iq, iv;      // of the first joint (the others follow)
  V3 B;            // the U joint's centre (world)
  M3 R1p;          // the first joint's placement rotation (world)
  V3 a1;           // its axis in its frame
  M3 R2p;          // the second joint's placement rotation (in the first joint's frame)
  V3 a2;           // its axis in its frame
  M3 R3p;          // the prismatic joint's placement rotation (in the second joint's frame)
  V3 ap;           // its axis in its frame
  double s;        // the closure point's offset along the prismatic axis
  V3 c;            // the closure point on the platform (platform frame)
  double th = 0, ph = 0, l = 0;  // joint coordinates (the branch to stay on)
  // at the last motion (world): joint axes, S, r = S - B, bodies' orientations, rates
  V3 a1w = V3::Zero(), a2w = V3::Zero(), apw = V3::Zero(), S = V3::Zero(), r = V3::Zero(), w1 = V3::Zero(),
     w2 = V3::Zero();
  M3 Rb1 = M3::Identity(), Rb2 = M3::Identity(), Rb3 = M3::Identity(), J = M3::Identity();
  double ld = 0;
};

// The typed layout (simulation/plants/ups.py UpsLayout): one struct per leg.
struct LegLayout {
  int joint, iq, iv;  // of the leg's first joint (the other two follow)
  std::vector<double> geo, anchor;  // B 3, R1p 9, a1 3, R2p 9, a2 3, R3p 9, ap 3, s 1 (row-major rotations, B and
                                    // R1p in the world); the closure point c on the platform (platform frame, 3)
  LegLayout(int j, int q, int v, const bp::object& g, const bp::object& c)
      : joint(j), iq(q), iv(v), geo(doubles(g, 40, "UpsLeg.geo")), anchor(doubles(c, 3, "UpsLeg.anchor")) {}
};
struct UpsLayout {
  int ff_joint, ff_iq, ff_iv;
  std::vector<LegLayout> legs;
  std::vector<int> free_iq, free_iv;  // the unconstrained 1-DOF joints: X[7 + k], nu[6 + k]
  UpsLayout(int j, int q, int v, const bp::list& l, const bp::list& fq, const bp::list& fv)
      : ff_joint(j), ff_iq(q), ff_iv(v), legs(items<LegLayout>(l, "UpsLayout.legs")), free_iq(ints(fq)), free_iv(ints(fv)) {
    if (free_iq.size() != free_iv.size()) throw std::invalid_argument("UpsLayout: free_iq and free_iv differ in length");
  }
};

class UpsPlant : public ReducedPlant {
 public:
  using Layout = UpsLayout;
  UpsPlant(bp::object model, bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
           bp::list actuated_v, double h, int substeps, int frame_id, double v_max, const Layout& layout)
      : ReducedPlant(model, q, v, tau_applied, frame_pose, actuated_v, h, substeps, frame_id, v_max,
                     7 + static_cast<Eigen::Index>(layout.free_iq.size()),
                     6 + static_cast<Eigen::Index>(layout.free_iq.size()), "outside the legs' reach",
                     !layout.free_iq.empty()),
        ff_joint_(layout.ff_joint), ff_iq_(layout.ff_iq), ff_iv_(layout.ff_iv), free_iq_(layout.free_iq),
        free_iv_(layout.free_iv) {
    for (size_t k = 0; k < free_iq_.size(); ++k)
      if (free_iq_[k] < 0 || free_iq_[k] >= m_.nq || free_iv_.at(k) < 0 || free_iv_[k] >= m_.nv)
        throw std::invalid_argument("UpsPlant: a free joint's index is out of range");
    check_joint(ff_joint_);
    if (ff_iq_ < 0 || ff_iq_ + 7 > m_.nq || ff_iv_ < 0 || ff_iv_ + 6 > m_.nv)
      throw std::invalid_argument("UpsPlant: free-flyer index out of range");
    const Map qm = q_.map();
    for (const LegLayout& ll : layout.legs) {
      const double* g = ll.geo.data();
      Leg L;
      L.joint = ll.joint;
      check_joint(L.joint + 2);
      L.iq = ll.iq;
      L.iv = ll.iv;
      L.B = V3(g[0], g[1], g[2]);
      L.R1p = rows3(g + 3);
      L.a1 = V3(g[12], g[13], g[14]);
      L.R2p = rows3(g + 15);
      L.a2 = V3(g[24], g[25], g[26]);
      L.R3p = rows3(g + 27);
      L.ap = V3(g[36], g[37], g[38]);
      L.s = g[39];
      L.c = V3(ll.anchor[0], ll.anchor[1], ll.anchor[2]);
      legs_.push_back(L);
    }
    frame_joint_ = static_cast<int>(m_.frames[frame_id].parentJoint);
    bool blocks = d_.nvSubtree[ff_joint_] == 6 + static_cast<int>(free_iv_.size());
    for (size_t k = 0; k < free_iv_.size(); ++k) blocks = blocks && free_iv_[k] == ff_iv_ + 6 + static_cast<int>(k);
    for (const auto& L : legs_) blocks = blocks && d_.nvSubtree[L.joint] == 3;
    if (!blocks)
      throw std::invalid_argument("UpsPlant: the platform's subtree must be the platform and its free joints, each "
                                  "leg's its three joints");
    start_from(qm.data());
    from_tree(qm.data(), v_.map().data(), X_, nu_);
  }

 protected:
  void start_from(const double* q) override {
    for (auto& L : legs_) {
      L.th = q[L.iq];
      L.ph = q[L.iq + 1];
      L.l = q[L.iq + 2];
    }
  }

  void from_tree(const double* q, const double* v, Vector& X, Vector& nu) const override {
    X.head<7>() = Eigen::Map<const Eigen::Matrix<double, 7, 1>>(q + ff_iq_);
    const M3 R = rotation(X);
    nu.head<3>() = R * Eigen::Map<const V3>(v + ff_iv_);
    nu.segment<3>(3) = R * Eigen::Map<const V3>(v + ff_iv_ + 3);
    for (size_t k = 0; k < free_iq_.size(); ++k) {
      X[7 + k] = q[free_iq_[k]];
      nu[6 + k] = v[free_iv_[k]];
    }
  }

  static M3 rotation(const Eigen::Ref<const Vector>& X) { return free_flyer_rotation(X.data()); }

  bool motion(const Eigen::Ref<const Vector>& X, const Eigen::Ref<const Vector>& nu) override {
    if (!X.allFinite() || !nu.allFinite()) return false;
    R_ = rotation(X);
    p_ = X.head<3>();
    pd_ = nu.head<3>();
    w_ = nu.segment<3>(3);
    qt_.segment<7>(ff_iq_) = X.head<7>();
    for (size_t k = 0; k < free_iq_.size(); ++k) qt_[free_iq_[k]] = X[7 + k];
    W_.setZero();
    a0_.setZero();
    W_.block<3, 3>(ff_iv_, 0) = R_.transpose();
    W_.block<3, 3>(ff_iv_ + 3, 3) = R_.transpose();
    for (size_t k = 0; k < free_iq_.size(); ++k) W_(free_iv_[k], 6 + k) = 1.0;
    a0_.segment<3>(ff_iv_) = -(R_.transpose() * w_).cross(R_.transpose() * pd_);
    for (auto& L : legs_) {
      const V3 Rc = R_ * L.c;
      L.S = p_ + Rc;
      const V3 d = L.R1p.transpose() * (L.S - L.B);  // in the first joint's frame
      const double len = d.norm();
      if (!(len > 0)) return false;
      const V3 dh = d / len;
      // the second angle: a1 . Rot(a2', phi) ap1 = a1 . dh, a2' and ap1 in the first joint's frame
      const V3 a2p = L.R2p * L.a2, ap1 = L.R2p * (L.R3p * L.ap);
      const V3 par = a2p * a2p.dot(ap1), perp = ap1 - par, cr = a2p.cross(ap1);
      const double A = L.a1.dot(perp), B = L.a1.dot(cr), K = L.a1.dot(dh) - L.a1.dot(par);
      const double Rn = std::hypot(A, B);
      if (!(std::abs(K) <= Rn)) return false;
      const double base = std::atan2(B, A), c = std::acos(K / Rn);
      const double p1 = unwrap(base + c, L.ph), p2 = unwrap(base - c, L.ph);
      L.ph = std::abs(p1 - L.ph) <= std::abs(p2 - L.ph) ? p1 : p2;
      const V3 w = std::cos(L.ph) * perp + std::sin(L.ph) * cr + par;  // Rot(a2', phi) ap1
      // the first angle: the rotation about a1 taking w to dh
      const double ax_w = L.a1.dot(w), ax_d = L.a1.dot(dh);
      L.th = unwrap(std::atan2(L.a1.dot(w.cross(dh)), w.dot(dh) - ax_w * ax_d), L.th);
      L.l = len - L.s;
      qt_[L.iq] = L.th;
      qt_[L.iq + 1] = L.ph;
      qt_[L.iq + 2] = L.l;
      L.Rb1 = L.R1p * Eigen::AngleAxisd(L.th, L.a1).toRotationMatrix();
      L.Rb2 = L.Rb1 * L.R2p * Eigen::AngleAxisd(L.ph, L.a2).toRotationMatrix();
      L.Rb3 = L.Rb2 * L.R3p;
      L.a1w = L.R1p * L.a1;
      L.a2w = L.Rb1 * a2p;
      L.apw = L.Rb3 * L.ap;
      L.r = L.S - L.B;
      L.J.col(0) = L.a1w.cross(L.r);
      L.J.col(1) = L.a2w.cross(L.r);
      L.J.col(2) = L.apw;
      // rows of W: J^-1 [I, -[Rc]x]; drift: J^-1 (omega x (omega x Rc) - gamma)
      const M3 Jinv = L.J.inverse();
      Eigen::Matrix<double, 3, 6> G;
      G.leftCols<3>().setIdentity();
      G.rightCols<3>() = -pinocchio::skew(Rc);
      W_.block<3, 6>(L.iv, 0) = Jinv * G;
      const V3 Sd = pd_ + w_.cross(Rc);
      const V3 rates = Jinv * Sd;
      L.w1 = L.a1w * rates[0];
      L.w2 = L.a2w * rates[1];
      L.ld = rates[2];
      const V3 Om = L.w1 + L.w2;
      const V3 gamma = L.w1.cross(L.w2).cross(L.r) + Om.cross(Sd) + Om.cross(L.apw) * L.ld;
      a0_.segment<3>(L.iv) = Jinv * (w_.cross(w_.cross(Rc)) - gamma);
    }
    vt_.noalias() = W_ * nu;
    return qt_.allFinite() && vt_.allFinite();
  }

  // A = W^T M W knowing W: M is block diagonal over the legs and the platform's subtree; a leg's rows
  // see the twist only, the platform's are diag(R^T, R^T), the free joints' (after it) the identity.
  void tree_inertia() override {
    A_.setZero();
    for (const auto& L : legs_) {
      Eigen::Matrix3d Mb = d_.M.block<3, 3>(L.iv, L.iv);
      Mb.triangularView<Eigen::StrictlyLower>() = Mb.transpose();
      const Eigen::Matrix<double, 3, 6> Wl = W_.block<3, 6>(L.iv, 0);
      A_.topLeftCorner<6, 6>().noalias() += Wl.transpose() * Mb * Wl;
    }
    const Eigen::Index n_f = static_cast<Eigen::Index>(free_iq_.size());
    auto M = d_.M.block(ff_iv_, ff_iv_, 6 + n_f, 6 + n_f);
    M.triangularView<Eigen::StrictlyLower>() = M.transpose();
    Eigen::Matrix<double, 6, 6> Wp = Eigen::Matrix<double, 6, 6>::Zero();
    Wp.topLeftCorner<3, 3>() = R_.transpose();
    Wp.bottomRightCorner<3, 3>() = R_.transpose();
    const Eigen::Matrix<double, 6, 6> Mpp = M.topLeftCorner<6, 6>();
    A_.topLeftCorner<6, 6>().noalias() += Wp.transpose() * Mpp * Wp;
    A_.bottomLeftCorner(n_f, 6).noalias() = M.bottomLeftCorner(n_f, 6) * Wp;
    A_.topRightCorner(6, n_f) = A_.bottomLeftCorner(n_f, 6).transpose();
    A_.bottomRightCorner(n_f, n_f) = M.bottomRightCorner(n_f, n_f);
  }

  void add_bodies(const V3& g) override {
    const Partial none = Partial::Zero(3, 6);
    const V3 zero = V3::Zero();
    Partial Jo = none, Jw = none;  // the platform: nu = (p_dot, omega)
    Jo.leftCols<3>().setIdentity();
    Jw.rightCols<3>().setIdentity();
    add_body(m_.inertias[ff_joint_], R_, Jo, zero, w_, Jw, zero, g);
    for (const auto& L : legs_) {
      const Partial J1 = L.a1w * W_.row(L.iv);
      add_body(m_.inertias[L.joint], L.Rb1, none, zero, L.w1, J1, L.a1w * a0_[L.iv], g);
      const Partial J2 = J1 + L.a2w * W_.row(L.iv + 1);
      const V3 Om = L.w1 + L.w2;
      const V3 alpha2 = L.a1w * a0_[L.iv] + L.a2w * a0_[L.iv + 1] + L.w1.cross(L.w2);
      add_body(m_.inertias[L.joint + 1], L.Rb2, none, zero, Om, J2, alpha2, g);
      // the prismatic body turns with the second; its origin B + a_p l slides along the leg
      const V3 o = L.apw * L.l;
      Partial Jo3 = L.apw * W_.row(L.iv + 2);
      for (Eigen::Index c = 0; c < 6; ++c) Jo3.col(c) -= o.cross(J2.col(c));
      const V3 ao3 = alpha2.cross(o) + Om.cross(Om.cross(o)) + 2.0 * Om.cross(L.apw) * L.ld + L.apw * a0_[L.iv + 2];
      add_body(m_.inertias[L.joint + 2], L.Rb3, Jo3, ao3, Om, J2, alpha2, g);
    }
  }

  void integrate(Vector& X, const Vector& nu, double h) const override {
    integrate_free_flyer(X.data(), nu.head<3>(), nu.segment<3>(3), h);
    for (size_t k = 0; k < free_iq_.size(); ++k) X[7 + k] += h * nu[6 + k];
  }

  pinocchio::SE3 frame_placement(const Vector& X) override {
    const pinocchio::SE3& fM = m_.frames[frame_id_].placement;
    if (frame_joint_ == ff_joint_) return pinocchio::SE3(rotation(X), X.head<3>()) * fM;
    pinocchio::forwardKinematics(m_, d_, qt_);
    return pinocchio::updateFramePlacement(m_, d_, frame_id_);
  }

 private:
  int ff_joint_, ff_iq_, ff_iv_, frame_joint_ = 0;
  std::vector<int> free_iq_, free_iv_;
  std::vector<Leg> legs_;
  M3 R_ = M3::Identity();
  V3 p_ = V3::Zero(), pd_ = V3::Zero(), w_ = V3::Zero();
};

}  // namespace

void export_ups_plant() {
  bp::class_<LegLayout>("UpsLeg", "One U-P-S leg of UpsPlant's layout (simulation/plants/ups.py UpsLayout).",
                        bp::init<int, int, int, bp::object, bp::object>((bp::arg("joint"), "iq", "iv", "geo", "anchor")))
      .def_readonly("joint", &LegLayout::joint);
  bp::class_<UpsLayout>("UpsLayout", "UpsPlant's layout: the platform's free flyer, the legs, the free joints.",
                        bp::init<int, int, int, bp::list, bp::list, bp::list>(
                            (bp::arg("ff_joint"), "ff_iq", "ff_iv", "legs", "free_iq", "free_iv")))
      .def_readonly("ff_joint", &UpsLayout::ff_joint);
  reduced::export_reduced_plant<UpsPlant>(
      "UpsPlant", "A platform on U-P-S legs in reduced coordinates (see ups_plant.cpp).");
}

}  // namespace parallel_dyn
