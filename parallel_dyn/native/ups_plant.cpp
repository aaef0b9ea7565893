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
// reduced_plant.hpp's: each leg's three bodies summed in Kane's form in its joint rates (a 3 x 3 share,
// mapped through the leg's rows of W), the platform in Kane's form, or with such joints its subtree from
// crba and rnea on a model of the subtree alone (the legs locked); the pose moves as Pinocchio
// integrates a free flyer, M+ = M exp6(h v_local). No trigonometric call but the two angles' atan2.

#include "reduced_plant.hpp"  // first: it includes Python.h

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

namespace parallel_dyn {
namespace {

using namespace reduced;
using P6 = Eigen::Matrix<double, 3, 6>;  // a body's partial velocities d(velocity)/d(nu) (Kane's form: nu is the twist)

// The rotation by the angle of cosine c and sine s about the unit axis a (Rodrigues).
inline M3 axis_rotation(const V3& a, double c, double s) {
  return c * M3::Identity() + s * pinocchio::skew(a) + (1.0 - c) * a * a.transpose();
}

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
  double cph = 1, sph = 0;       // the cosine and sine of ph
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
  pinocchio::Model platform;          // with free joints: the model of the platform's subtree alone (legs locked)
  UpsLayout(int j, int q, int v, const bp::list& l, const bp::list& fq, const bp::list& fv, const bp::object& pm)
      : ff_joint(j), ff_iq(q), ff_iv(v), legs(items<LegLayout>(l, "UpsLayout.legs")), free_iq(ints(fq)), free_iv(ints(fv)) {
    if (free_iq.size() != free_iv.size()) throw std::invalid_argument("UpsLayout: free_iq and free_iv differ in length");
    if (!free_iq.empty()) {
      bp::extract<const pinocchio::Model&> e(pm);
      if (!e.check()) throw std::invalid_argument("UpsLayout: free joints need the platform's subtree as a pinocchio Model");
      platform = e();
    }
  }
};

class UpsPlant : public ReducedPlant {
 public:
  using Layout = UpsLayout;
  UpsPlant(bp::object model, bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
           bp::list actuated_v, double h, int substeps, int frame_id, double v_max, const Layout& layout)
      : ReducedPlant(model, q, v, tau_applied, frame_pose, actuated_v, h, substeps, frame_id, v_max,
                     7 + static_cast<Eigen::Index>(layout.free_iq.size()),
                     6 + static_cast<Eigen::Index>(layout.free_iq.size()), "outside the legs' reach"),
        ff_joint_(layout.ff_joint), ff_iq_(layout.ff_iq), ff_iv_(layout.ff_iv), free_iq_(layout.free_iq),
        free_iv_(layout.free_iv), sub_(layout.platform), sub_d_(sub_) {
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
    for (size_t k = 0; k < free_iq_.size(); ++k) blocks = blocks && free_iq_[k] == ff_iq_ + 7 + static_cast<int>(k);
    if (!blocks)
      throw std::invalid_argument("UpsPlant: the platform's subtree must be the platform and its free joints, each "
                                  "leg's its three joints");
    if (!free_iq_.empty()) {  // the platform's model: its joints are the platform's, then the free ones, in order
      const int n_f = static_cast<int>(free_iq_.size());
      if (sub_.nq != 7 + n_f || sub_.nv != 6 + n_f || static_cast<int>(sub_.njoints) != 2 + n_f)
        throw std::invalid_argument("UpsPlant: the platform's model is not the platform and its free joints");
      sub_joint_.assign(1, 0);
      sub_joint_.push_back(ff_joint_);
      for (int k = 0; k < n_f; ++k)
        for (pinocchio::JointIndex i = 1; i < m_.njoints; ++i)
          if (m_.joints[i].idx_v() == free_iv_[static_cast<size_t>(k)]) sub_joint_.push_back(static_cast<int>(i));
      if (static_cast<int>(sub_joint_.size()) != 2 + n_f)
        throw std::invalid_argument("UpsPlant: a free joint's velocity index is no joint's");
    }
    start_from(qm.data());
    from_tree(qm.data(), v_.map().data(), X_, nu_);
  }

 protected:
  void start_from(const double* q) override {
    for (auto& L : legs_) {
      L.th = q[L.iq];
      L.ph = q[L.iq + 1];
      L.l = q[L.iq + 2];
      L.cph = std::cos(L.ph);
      L.sph = std::sin(L.ph);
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
      // phi = atan2(B, A) +- acos(K / Rn) by its cosine and sine (no trigonometric call); the branch
      // whose direction is nearest the last one's
      const double ca = A / Rn, sa = B / Rn, k = K / Rn, sc = std::sqrt(std::max(0.0, 1.0 - k * k));
      double cph = ca * k - sa * sc, sph = sa * k + ca * sc;
      if ((ca * k + sa * sc) * L.cph + (sa * k - ca * sc) * L.sph > cph * L.cph + sph * L.sph) {
        cph = ca * k + sa * sc;
        sph = sa * k - ca * sc;
      }
      L.cph = cph;
      L.sph = sph;
      L.ph = unwrap(std::atan2(sph, cph), L.ph);
      const V3 w = cph * perp + sph * cr + par;  // Rot(a2', phi) ap1
      // the first angle: the rotation about a1 taking w to dh
      const double ax_w = L.a1.dot(w), ax_d = L.a1.dot(dh);
      const double y = L.a1.dot(w.cross(dh)), x = w.dot(dh) - ax_w * ax_d, n1 = std::hypot(x, y);
      const double cth = n1 > 0 ? x / n1 : 1.0, sth = n1 > 0 ? y / n1 : 0.0;
      L.th = unwrap(std::atan2(sth, cth), L.th);
      L.l = len - L.s;
      qt_[L.iq] = L.th;
      qt_[L.iq + 1] = L.ph;
      qt_[L.iq + 2] = L.l;
      L.Rb1 = L.R1p * axis_rotation(L.a1, cth, sth);
      L.Rb2 = L.Rb1 * L.R2p * axis_rotation(L.a2, cph, sph);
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

  // The platform's subtree (the platform and the joints it carries) from crba and rnea on its own model:
  // A += Wp^T M Wp, rhs -= Wp^T (M a0 + b) with Wp = diag(R^T, R^T, I) its rows of W. The inertias and
  // gravity are read from the caller's Model every step.
  void add_platform_subtree() {
    const Eigen::Index n = sub_.nv;
    for (size_t k = 1; k < sub_joint_.size(); ++k) sub_.inertias[k] = m_.inertias[static_cast<size_t>(sub_joint_[k])];
    sub_.gravity = m_.gravity;
    const auto qs = qt_.segment(ff_iq_, sub_.nq);
    const Vector b = pinocchio::rnea(sub_, sub_d_, qs, vt_.segment(ff_iv_, n), a0_.segment(ff_iv_, n));
    joint_inertia_upper(sub_, sub_d_, qs);
    sub_d_.M.triangularView<Eigen::StrictlyLower>() = sub_d_.M.transpose();
    // Wp = diag(R^T, R^T, I): rotate the platform's 3-row and 3-column blocks of M and b
    Matrix& M = sub_d_.M;
    for (Eigen::Index c = 0; c < 6; c += 3) M.middleCols<3>(c) = M.middleCols<3>(c) * R_.transpose();
    for (Eigen::Index r = 0; r < 6; r += 3) M.middleRows<3>(r) = R_ * M.middleRows<3>(r);
    A_ += M;
    rhs_.head<3>() -= R_ * b.head<3>();
    rhs_.segment<3>(3) -= R_ * b.segment<3>(3);
    rhs_.tail(n - 6) -= b.tail(n - 6);
  }

  void add_bodies(const V3& g) override {
    const P6 none = P6::Zero();
    const V3 zero = V3::Zero();
    if (free_iq_.empty()) {
      P6 Jo = none, Jw = none;  // the platform: nu = (p_dot, omega)
      Jo.leftCols<3>().setIdentity();
      Jw.rightCols<3>().setIdentity();
      add_body(m_.inertias[ff_joint_], R_, Jo, zero, w_, Jw, zero, g);
    } else {
      add_platform_subtree();
    }
    // a leg's bodies in its joint rates (th_d, ph_d, l_d), 3 columns; its 3 x 3 share then maps through its
    // rows Wl of W: A += Wl^T M_l Wl, rhs -= Wl^T (M_l a0_l + b_l)
    const M3 none3 = M3::Zero();
    for (const auto& L : legs_) {
      M3 Ml = M3::Zero();
      V3 bl = V3::Zero();
      M3 J1 = M3::Zero(), J2 = M3::Zero(), Jo3;
      J1.col(0) = L.a1w;
      body_share(m_.inertias[L.joint], L.Rb1, none3, zero, L.w1, J1, L.a1w * a0_[L.iv], g, Ml, bl);
      J2.col(0) = L.a1w;
      J2.col(1) = L.a2w;
      const V3 Om = L.w1 + L.w2;
      const V3 alpha2 = L.a1w * a0_[L.iv] + L.a2w * a0_[L.iv + 1] + L.w1.cross(L.w2);
      body_share(m_.inertias[L.joint + 1], L.Rb2, none3, zero, Om, J2, alpha2, g, Ml, bl);
      // the prismatic body turns with the second; its origin B + a_p l slides along the leg
      const V3 o = L.apw * L.l;
      Jo3 << L.a1w.cross(o), L.a2w.cross(o), L.apw;
      const V3 ao3 = alpha2.cross(o) + Om.cross(Om.cross(o)) + 2.0 * Om.cross(L.apw) * L.ld + L.apw * a0_[L.iv + 2];
      body_share(m_.inertias[L.joint + 2], L.Rb3, Jo3, ao3, Om, J2, alpha2, g, Ml, bl);
      const Eigen::Matrix<double, 3, 6> Wl = W_.block<3, 6>(L.iv, 0);
      A_.topLeftCorner<6, 6>().noalias() += Wl.transpose() * (Ml * Wl);
      rhs_.head<6>().noalias() += Wl.transpose() * bl;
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
  pinocchio::Model sub_;          // the platform's subtree alone (with free joints)
  pinocchio::Data sub_d_;
  std::vector<int> sub_joint_;    // the caller's joint of each of sub_'s joints
  M3 R_ = M3::Identity();
  V3 p_ = V3::Zero(), pd_ = V3::Zero(), w_ = V3::Zero();
};

}  // namespace

void export_ups_plant() {
  bp::class_<LegLayout>("UpsLeg", "One U-P-S leg of UpsPlant's layout (simulation/plants/ups.py UpsLayout).",
                        bp::init<int, int, int, bp::object, bp::object>((bp::arg("joint"), "iq", "iv", "geo", "anchor")))
      .def_readonly("joint", &LegLayout::joint);
  bp::class_<UpsLayout>("UpsLayout", "UpsPlant's layout: the platform's free flyer, the legs, the free joints.",
                        bp::init<int, int, int, bp::list, bp::list, bp::list, bp::object>(
                            (bp::arg("ff_joint"), "ff_iq", "ff_iv", "legs", "free_iq", "free_iv",
                             bp::arg("platform") = bp::object())))
      .def_readonly("ff_joint", &UpsLayout::ff_joint);
  reduced::export_reduced_plant<UpsPlant>(
      "UpsPlant", "A platform on U-P-S legs in reduced coordinates (see ups_plant.cpp).");
}

}  // namespace parallel_dyn
