// A Delta-type closed chain as a plant in reduced coordinates: a platform that only translates (a
// free-flyer part held at its orientation, further parts on prismatic joints of it) driven by revolute
// arms through bars, each bar on a U joint at its arm (RY then RX, both through the elbow) and closed by
// a spherical joint on the bar's -z axis at a platform part. Parallelogram forearms give such chains.
//
// The state is x = (p, h): the free-flyer part's position p (3, world) and the prismatic coordinates
// h (m). Positions follow in closed form: each bar tip T = p + s + u h_part (s, u constant); the arm
// angle solves |E(q) - T| = l (A cos q + B sin q = K, the branch nearest the arm's last angle); the U
// angles come from the bar's direction in its elbow frame. Velocities and the drift a0 = W_dot xd come
// from each bar's 3 x 3 tip Jacobian J (arm, u1, u2): J [qd; u1d; u2d] = Td, J [qdd; ...] = Tdd - gamma,
// gamma the tip's acceleration at zero joint accelerations. With the tree velocity v = W(x) xd and
// a = W xdd + a0 the reduced equations are reduced_plant.hpp's (Kane's form), X = x and nu = xd, integrated
// by semi-implicit Euler (xd+ = xd + h xdd, x+ = x + h xd+).
// parallel_dyn/simulation/plants/translating.py reads the layout off a model and checks it; tests compare the tree
// accelerations with constraintDynamics.

#include "reduced_plant.hpp"  // first: it includes Python.h

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

namespace parallel_dyn {
namespace {

using namespace reduced;

struct Arm {
  int joint, iq, iv;
  V3 O, axis_local, axis;  // joint origin, axis in its frame and in the world
  M3 R0;                   // the joint frame's orientation at q = 0
  double q;                // angle (tree), the branch to stay on
  M3 R;                    // orientation at q
};

struct Bar {
  int joint, arm, iq, iv, part;  // joint: u1's (u2 is the next); part: -1 the free flyer, else a prismatic one
  V3 e, s;                // elbow in the arm's joint frame; tip offset from p (world)
  M3 Ru1;                 // the u1 joint's placement rotation in the arm frame
  double l;
  double u1, u2;
  V3 E, T, ax1, ax2;    // elbow, tip, the U joint's axes (world)
  M3 J;                 // tip Jacobian columns: arm, u1, u2
  M3 Rc, Rb;            // orientations of the cross (after u1) and of the bar (after u2)
};

// The typed layout (simulation/plants/translating.py TranslatingLayout, one struct per part, arm and bar).
struct PartLayout {  // a prismatic part on the platform
  int joint, iq, iv;
  std::vector<double> axis, geo;  // world direction of its motion (3); placement in the free flyer: t, R row-major (12)
  PartLayout(int j, int q, int v, const bp::object& a, const bp::object& g)
      : joint(j), iq(q), iv(v), axis(doubles(a, 3, "TranslatingPart.axis")), geo(doubles(g, 12, "TranslatingPart.geo")) {}
};
struct ArmLayout {  // a revolute arm on the world
  int joint, iq, iv;
  std::vector<double> geo;  // O (3), R0 row-major (9), axis in the joint frame (3)
  ArmLayout(int j, int q, int v, const bp::object& g) : joint(j), iq(q), iv(v), geo(doubles(g, 15, "TranslatingArm.geo")) {}
};
struct BarLayout {  // a bar on a U joint of an arm, closed on a platform part
  int joint, arm, iq, iv, part;  // the U joint's first joint; the arm's index; part -1: the free flyer
  std::vector<double> geo;       // elbow e (3), R_u1 row-major (9), tip offset s (3, world), l
  BarLayout(int j, int a, int q, int v, int p, const bp::object& g)
      : joint(j), arm(a), iq(q), iv(v), part(p), geo(doubles(g, 16, "TranslatingBar.geo")) {}
};
struct TranslatingLayout {
  int ff_joint, ff_iq, ff_iv;
  std::vector<PartLayout> parts;
  std::vector<ArmLayout> arms;
  std::vector<BarLayout> bars;
  TranslatingLayout(int j, int q, int v, const bp::list& p, const bp::list& a, const bp::list& b)
      : ff_joint(j), ff_iq(q), ff_iv(v), parts(items<PartLayout>(p, "TranslatingLayout.parts")),
        arms(items<ArmLayout>(a, "TranslatingLayout.arms")), bars(items<BarLayout>(b, "TranslatingLayout.bars")) {}
};

class TranslatingPlant : public ReducedPlant {
 public:
  using Layout = TranslatingLayout;
  TranslatingPlant(bp::object model, bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
                   bp::list actuated_v, double h, int substeps, int frame_id, double v_max, const Layout& layout)
      : ReducedPlant(model, q, v, tau_applied, frame_pose, actuated_v, h, substeps, frame_id, v_max,
                     3 + static_cast<Eigen::Index>(layout.parts.size()),
                     3 + static_cast<Eigen::Index>(layout.parts.size()), "outside the arms' reach"),
        ff_iq_(layout.ff_iq), ff_iv_(layout.ff_iv) {
    if (ff_iq_ < 0 || ff_iq_ + 7 > m_.nq || ff_iv_ < 0 || ff_iv_ + 6 > m_.nv)
      throw std::invalid_argument("TranslatingPlant: free-flyer index out of range");
    const Eigen::Index n_part = static_cast<Eigen::Index>(layout.parts.size());
    ff_joint_ = layout.ff_joint;
    for (const PartLayout& p : layout.parts) {
      part_joint_.push_back(p.joint);
      part_iq_.push_back(p.iq);
      part_iv_.push_back(p.iv);
      part_axis_.push_back(V3(p.axis[0], p.axis[1], p.axis[2]));
      part_t_.push_back(V3(p.geo[0], p.geo[1], p.geo[2]));
      part_R_.push_back(rows3(p.geo.data() + 3));
    }
    const Map qm = q_.map();
    for (const ArmLayout& al : layout.arms) {
      const double* g = al.geo.data();
      Arm a;
      a.R.setIdentity();
      a.joint = al.joint;
      a.iq = al.iq;
      a.iv = al.iv;
      a.O = V3(g[0], g[1], g[2]);
      a.R0 = rows3(g + 3);
      a.axis_local = V3(g[12], g[13], g[14]);
      a.axis = a.R0 * a.axis_local;
      a.q = qm[a.iq];
      arms_.push_back(a);
    }
    std::vector<bool> first(layout.arms.size(), true);
    for (size_t k = 0; k < layout.bars.size(); ++k) {
      const BarLayout& bl = layout.bars[k];
      const double* g = bl.geo.data();
      Bar b;
      b.E = b.T = b.ax1 = b.ax2 = V3::Zero();
      b.J.setZero();
      b.Rc.setIdentity();
      b.Rb.setIdentity();
      b.joint = bl.joint;
      b.arm = bl.arm;
      b.iq = bl.iq;
      b.iv = bl.iv;
      b.part = bl.part;
      if (b.arm < 0 || b.arm >= static_cast<int>(arms_.size()) || b.part < -1 || b.part >= n_part)
        throw std::invalid_argument("TranslatingPlant: a bar's arm or part index is out of range");
      b.e = V3(g[0], g[1], g[2]);
      b.Ru1 = rows3(g + 3);
      b.s = V3(g[12], g[13], g[14]);
      b.l = g[15];
      b.u1 = qm[b.iq];
      b.u2 = qm[b.iq + 1];
      if (first[b.arm]) leading_.push_back(static_cast<int>(k));  // the bar that sets its arm's angle
      first[b.arm] = false;
      bars_.push_back(b);
    }
    if (leading_.size() != arms_.size()) throw std::invalid_argument("TranslatingPlant: an arm without a bar");
    quat_ = qm.segment<4>(ff_iq_ + 3);
    R_p_ = Eigen::Quaterniond(quat_[3], quat_[0], quat_[1], quat_[2]).toRotationMatrix();
    for (int j : part_joint_) check_joint(j);
    for (const auto& a : arms_) check_joint(a.joint);
    for (const auto& b : bars_) check_joint(b.joint + 1);
    check_joint(ff_joint_);
    R_parts_.push_back(R_p_);  // body orientations of the parts: the free flyer, then the prismatic ones
    for (size_t j = 0; j < part_R_.size(); ++j) R_parts_.push_back(R_p_ * part_R_[j]);
    frame_joint_ = static_cast<int>(m_.frames[frame_id].parentJoint);
    from_tree(qm.data(), v_.map().data(), X_, nu_);
  }


 protected:
  // The branches to stay on: the arms' and bars' angles of q.
  void start_from(const double* q) override {
    for (auto& a : arms_) a.q = q[a.iq];
    for (auto& b : bars_) {
      b.u1 = q[b.iq];
      b.u2 = q[b.iq + 1];
    }
  }

  // x, xd of a tree state: the free flyer's position and world velocity, the prismatic coordinates.
  void from_tree(const double* q, const double* v, Vector& x, Vector& xd) const override {
    const Eigen::Map<const V3> p(q + ff_iq_), vl(v + ff_iv_);
    x.head<3>() = p;
    xd.head<3>() = R_p_ * vl;  // the free flyer's linear velocity is in its own frame
    for (size_t j = 0; j < part_iq_.size(); ++j) {
      x[3 + j] = q[part_iq_[j]];
      xd[3 + j] = v[part_iv_[j]];
    }
  }

  bool motion(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& xd) override {
    const V3 p = x.head<3>();
    qt_.segment<3>(ff_iq_) = p;
    qt_.segment<4>(ff_iq_ + 3) = quat_;
    W_.setZero();
    a0_.setZero();
    W_.block<3, 3>(ff_iv_, 0) = R_p_.transpose();
    for (size_t j = 0; j < part_iq_.size(); ++j) {
      qt_[part_iq_[j]] = x[3 + j];
      W_(part_iv_[j], 3 + j) = 1.0;
    }
    // positions: tips, arm angles (from each arm's leading bar), U angles
    for (auto& b : bars_) b.T = p + b.s + (b.part >= 0 ? V3(part_axis_[b.part] * x[3 + b.part]) : V3::Zero());
    for (size_t i = 0; i < arms_.size(); ++i) {
      Arm& a = arms_[i];
      const Bar& b = bars_[leading_[i]];
      const V3 d = a.R0.transpose() * (b.T - a.O);
      const V3 e_par = a.axis_local * a.axis_local.dot(b.e), e_perp = b.e - e_par, e_x = a.axis_local.cross(b.e);
      const double A = d.dot(e_perp), B = d.dot(e_x), K = 0.5 * (b.e.squaredNorm() + d.squaredNorm() - b.l * b.l) - d.dot(e_par);
      const double R = std::hypot(A, B);
      if (!(std::abs(K) <= R)) return false;
      const double phi = std::atan2(B, A), c = std::acos(K / R);
      const double q1 = unwrap(phi + c, a.q), q2 = unwrap(phi - c, a.q);
      a.q = std::abs(q1 - a.q) <= std::abs(q2 - a.q) ? q1 : q2;
      a.R = a.R0 * Eigen::AngleAxisd(a.q, a.axis_local).toRotationMatrix();
      qt_[a.iq] = a.q;
    }
    for (auto& b : bars_) {
      const Arm& a = arms_[b.arm];
      b.E = a.O + a.R * b.e;
      const M3 F = a.R * b.Ru1;
      const V3 u = F.transpose() * (b.T - b.E) / b.l;  // = (-s1 c2, s2, -c1 c2)
      b.u2 = std::asin(std::max(-1.0, std::min(1.0, u.y())));
      b.u1 = unwrap(std::atan2(-u.x(), -u.z()), b.u1);
      qt_[b.iq] = b.u1;
      qt_[b.iq + 1] = b.u2;
      // (sin u1, cos u1) c2 = (-u_x, -u_z), sin u2 = u_y
      const double c2 = std::hypot(u.x(), u.z()), s1 = -u.x() / c2, c1 = -u.z() / c2, s2 = u.y();
      M3 RY, RX;
      RY << c1, 0, s1, 0, 1, 0, -s1, 0, c1;
      RX << 1, 0, 0, 0, c2, -s2, 0, s2, c2;
      b.Rc.noalias() = F * RY;
      b.Rb.noalias() = b.Rc * RX;
      const V3 ax1 = F.col(1), ax2 = b.Rc.col(0);
      b.J.col(0) = a.axis.cross(b.T - a.O);
      b.J.col(1) = ax1.cross(b.T - b.E);
      b.J.col(2) = ax2.cross(b.T - b.E);
      b.ax1 = ax1;
      b.ax2 = ax2;
    }
    // velocities: J [qd, u1d, u2d] = Td = G xd, G = [I3, u_part]: the rows J^-1 G of W
    for (size_t k = 0; k < bars_.size(); ++k) {
      Bar& b = bars_[k];
      const Arm& a = arms_[b.arm];
      const M3 Jinv = b.J.inverse();
      V3 Td = xd.head<3>();
      if (b.part >= 0) Td += part_axis_[b.part] * xd[3 + b.part];
      const V3 rates = Jinv * Td;
      const bool leading = leading_[b.arm] == static_cast<int>(k);
      const int rows[3] = {a.iv, b.iv, b.iv + 1};
      for (int r = leading ? 0 : 1; r < 3; ++r) {
        W_.row(rows[r]).head<3>() = Jinv.row(r);
        if (b.part >= 0) W_(rows[r], 3 + b.part) = Jinv.row(r).dot(part_axis_[b.part]);
      }
      // gamma: the tip's acceleration at zero joint accelerations (the bar's own rates; its arm rate
      // equals the leading bar's to rounding)
      const V3 w0 = a.axis * rates[0], w1 = b.ax1 * rates[1], w2 = b.ax2 * rates[2];
      const V3 vE = w0.cross(b.E - a.O), r = b.T - b.E;
      const V3 gamma = w0.cross(Td) + w0.cross(w1).cross(r) + w1.cross(Td - vE) + (w0 + w1).cross(w2).cross(r) +
                       w2.cross(Td - vE);
      const V3 acc = -(Jinv * gamma);
      for (int r = leading ? 0 : 1; r < 3; ++r) a0_[rows[r]] = acc[r];
    }
    vt_ = W_ * xd;
    return qt_.allFinite() && vt_.allFinite();
  }

  void add_bodies(const V3& g) override {
    const Partial none = Partial::Zero(3, n_nu_);
    const V3 zero = V3::Zero();
    Partial Jo = none;  // the parts translate: their origins move with xd, no angular velocity
    Jo.leftCols<3>().setIdentity();
    add_body(m_.inertias[ff_joint_], R_parts_[0], Jo, zero, zero, none, zero, g);
    for (size_t j = 0; j < part_joint_.size(); ++j) {
      Partial Jp = Jo;
      Jp.col(3 + j) = part_axis_[j];
      add_body(m_.inertias[part_joint_[j]], R_parts_[j + 1], Jp, zero, zero, none, zero, g);
    }
    for (const auto& a : arms_) {
      const Partial Jw = a.axis * W_.row(a.iv);
      add_body(m_.inertias[a.joint], a.R, none, zero, a.axis * vt_[a.iv], Jw, a.axis * a0_[a.iv], g);
    }
    for (const auto& b : bars_) {
      const Arm& a = arms_[b.arm];
      // both U bodies turn about the elbow E, which moves with the arm
      const V3 rE = b.E - a.O, w0 = a.axis * vt_[a.iv], w1 = b.ax1 * vt_[b.iv], w2 = b.ax2 * vt_[b.iv + 1];
      const Partial JE = a.axis.cross(rE) * W_.row(a.iv);
      const V3 aE0 = a.axis.cross(rE) * a0_[a.iv] + w0.cross(w0.cross(rE));
      Partial Jw = a.axis * W_.row(a.iv) + b.ax1 * W_.row(b.iv);
      V3 alpha0 = a.axis * a0_[a.iv] + b.ax1 * a0_[b.iv] + w0.cross(w1);
      add_body(m_.inertias[b.joint], b.Rc, JE, aE0, w0 + w1, Jw, alpha0, g);
      Jw += b.ax2 * W_.row(b.iv + 1);
      alpha0 += b.ax2 * a0_[b.iv + 1] + (w0 + w1).cross(w2);
      add_body(m_.inertias[b.joint + 1], b.Rb, JE, aE0, w0 + w1 + w2, Jw, alpha0, g);
    }
  }

  void integrate(Vector& x, const Vector& xd, double h) const override { x += h * xd; }

  // The task frame's placement at x (world): closed form on a platform part, else by forward kinematics.
  pinocchio::SE3 frame_placement(const Vector& x) override {
    const pinocchio::SE3& fM = m_.frames[frame_id_].placement;
    if (frame_joint_ == ff_joint_) return pinocchio::SE3(R_p_, x.head<3>()) * fM;
    for (size_t j = 0; j < part_joint_.size(); ++j)
      if (frame_joint_ == part_joint_[j]) return pinocchio::SE3(R_parts_[j + 1], part_origin(x, j)) * fM;
    pinocchio::forwardKinematics(m_, d_, qt_);
    return pinocchio::updateFramePlacement(m_, d_, frame_id_);
  }

  // The origin (world) of prismatic part j's joint frame at x.
  V3 part_origin(const Vector& x, size_t j) const {
    return x.head<3>() + R_p_ * part_t_[j] + part_axis_[j] * x[3 + j];
  }

 private:
  int ff_iq_, ff_iv_;
  std::vector<int> part_iq_, part_iv_;
  int ff_joint_ = 0, frame_joint_ = 0;
  std::vector<int> part_joint_;
  std::vector<V3> part_axis_, part_t_;  // world direction of motion; placement in the free flyer's frame
  std::vector<M3> part_R_, R_parts_;    // placement rotation; the parts' orientations (free flyer first)
  std::vector<Arm> arms_;
  std::vector<Bar> bars_;
  std::vector<int> leading_;
  Eigen::Vector4d quat_;
  M3 R_p_;
};

}  // namespace

void export_translating_plant() {
  bp::class_<PartLayout>("TranslatingPart", "A prismatic part on the platform (simulation/plants/translating.py TranslatingLayout).",
                         bp::init<int, int, int, bp::object, bp::object>((bp::arg("joint"), "iq", "iv", "axis", "geo")))
      .def_readonly("joint", &PartLayout::joint);
  bp::class_<ArmLayout>("TranslatingArm", "A revolute arm on the world (simulation/plants/translating.py TranslatingLayout).",
                        bp::init<int, int, int, bp::object>((bp::arg("joint"), "iq", "iv", "geo")))
      .def_readonly("joint", &ArmLayout::joint);
  bp::class_<BarLayout>("TranslatingBar", "A bar on an arm's U joint (simulation/plants/translating.py TranslatingLayout).",
                        bp::init<int, int, int, int, int, bp::object>((bp::arg("joint"), "arm", "iq", "iv", "part", "geo")))
      .def_readonly("joint", &BarLayout::joint);
  bp::class_<TranslatingLayout>("TranslatingLayout", "TranslatingPlant's layout: the free flyer, parts, arms and bars.",
                                bp::init<int, int, int, bp::list, bp::list, bp::list>(
                                    (bp::arg("ff_joint"), "ff_iq", "ff_iv", "parts", "arms", "bars")))
      .def_readonly("ff_joint", &TranslatingLayout::ff_joint);
  reduced::export_reduced_plant<TranslatingPlant>(
      "TranslatingPlant",
      "A Delta-type plant (translating platform, U-S bars on revolute arms) in reduced coordinates "
      "(see translating_plant.cpp).");
}

}  // namespace parallel_dyn
