// The simulator's plant step in C++: zero-order-hold actuator torques, saturation, joint friction,
// Pinocchio's constrained forward dynamics (constraintDynamics with the model's Baumgarte terms) and
// semi-implicit Euler, for all the substeps of one control period, in one call from Python.
//
// It computes exactly what the Python loop of parallel_dyn.simulation computes, in the same order with
// the same operations (v+ = v + h a, q+ = integrate(q, h v+), tau = tau_a - (Fv v + Fc tanh(v/vs))),
// so both engines give the same trajectory to rounding. It works on the caller's objects: the
// pinocchio Model, Data, constraint models/datas and ProximalSettings are the ones Python created
// (taken through pinocchio's own boost.python converters, so a payload edited into the Model between
// steps is seen), and q, v and the outputs are numpy arrays updated in place (buffer protocol).
//
// The calls below are the explicit instantiations of libpinocchio_default (VectorXd arguments), so the
// Pinocchio code that runs is the wheel's own.

#include "buffers.hpp"  // first: it includes Python.h

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

namespace parallel_dyn {
namespace {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Vector = Eigen::VectorXd;
using ConstraintModels = std::vector<pinocchio::RigidConstraintModel>;
using ConstraintDatas = std::vector<pinocchio::RigidConstraintData>;

class PlantStepper {
 public:
  // q (nq), v (nv): the state, updated in place by step(). tau_applied (n_act): the saturated
  // torque of the last step. frame_pose (12): translation then row-major rotation of frame
  // `frame_id` at the start of the last recorded period (world frame).
  PlantStepper(bp::object model, bp::object data, bp::object cms, bp::object cds, bp::object prox,
               bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
               bp::list actuated_v, double h, int substeps, int frame_id, double v_max)
      : model_obj_(model), data_obj_(data), cms_obj_(cms), cds_obj_(cds), prox_obj_(prox),
        m_(bp::extract<const Model&>(model)()), d_(bp::extract<Data&>(data)()),
        cms_(bp::extract<const ConstraintModels&>(cms)()), cds_(bp::extract<ConstraintDatas&>(cds)()),
        prox_(bp::extract<pinocchio::ProximalSettings&>(prox)()),
        q_(q, m_.nq, "q", true), v_(v, m_.nv, "v", true),
        n_act_(bp::len(actuated_v)), tau_applied_(tau_applied, n_act_, "tau_applied", true),
        frame_pose_(frame_pose, 12, "frame_pose", true),
        h_(h), substeps_(substeps), frame_id_(frame_id), v_max_(v_max),
        qk_(m_.nq), qn_(m_.nq), vk_(m_.nv), tau_full_(Vector::Zero(m_.nv)), tau_(m_.nv) {
    if (substeps < 1) throw std::invalid_argument("substeps must be >= 1");
    if (!(h > 0)) throw std::invalid_argument("h must be > 0");
    if (frame_id < 0 || frame_id >= static_cast<int>(m_.nframes))
      throw std::invalid_argument("frame_id " + std::to_string(frame_id) + " is not a frame of the model");
    if (cms_.size() != cds_.size())
      throw std::invalid_argument("constraint models and datas differ in number");
    for (Eigen::Index k = 0; k < n_act_; ++k) {
      const int i = bp::extract<int>(actuated_v[k]);
      if (i < 0 || i >= m_.nv) throw std::invalid_argument("actuated velocity index out of range");
      idx_va_.push_back(i);
    }
    // constraintDynamics reads the sizes that this sets up in d; uninitialized, it reads garbage
    pinocchio::initConstraintDynamics(m_, d_, cms_, cds_);
  }

  // Saturation |tau_a| <= limit (n_act); call with an empty array for none.
  void set_torque_limit(bp::object limit) {
    limit_.resize(0);
    if (bp::len(limit) == 0) return;
    Buffer b(limit, n_act_, "torque_limit", false);
    limit_ = b.map();
  }

  // Friction tau_f = viscous v + coulomb tanh(v / v_smooth), (nv,) each; empty arrays for none.
  void set_friction(bp::object viscous, bp::object coulomb, double v_smooth) {
    fv_.resize(0);
    fc_.resize(0);
    if (bp::len(viscous) == 0) return;
    if (!(v_smooth > 0)) throw std::invalid_argument("friction v_smooth must be > 0");
    Buffer a(viscous, m_.nv, "friction viscous", false), b(coulomb, m_.nv, "friction coulomb", false);
    fv_ = a.map();
    fc_ = b.map();
    vs_ = v_smooth;
  }

  // One control period: tau_a held over `substeps` integration steps of h. Records the task frame's
  // placement at the period's start when `record`. Returns false when v is non-finite or
  // |v|_inf > v_max at the end (the state is left as computed, for the caller's message).
  bool step(bp::object tau_a, bool record) {
    {
      Input tau_in(tau_a, n_act_, "tau_a");
      Map tau_applied = tau_applied_.map();
      for (Eigen::Index k = 0; k < n_act_; ++k) {
        double t = tau_in[k];
        if (limit_.size()) t = std::min(std::max(t, -limit_[k]), limit_[k]);
        tau_applied[k] = t;
        tau_full_[idx_va_[k]] = t;
      }
    }
    Map q = q_.map(), v = v_.map();
    qk_ = q;
    vk_ = v;
    for (int s = 0; s < substeps_; ++s) {
      if (fv_.size())
        tau_ = tau_full_ - (fv_.cwiseProduct(vk_) + fc_.cwiseProduct((vk_ / vs_).unaryExpr(
                                                        [](double x) { return std::tanh(x); })));
      else
        tau_ = tau_full_;
      const Vector& a = pinocchio::constraintDynamics(m_, d_, qk_, vk_, tau_, cms_, cds_, prox_);
      if (record && s == 0) {  // constraintDynamics left the placements of qk in d
        const pinocchio::SE3& M = pinocchio::updateFramePlacement(m_, d_, frame_id_);
        Map pose = frame_pose_.map();
        pose.head<3>() = M.translation();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) pose[3 + 3 * r + c] = M.rotation()(r, c);
      }
      vk_ += h_ * a;
      pinocchio::integrate(m_, qk_, h_ * vk_, qn_);
      qk_.swap(qn_);
    }
    q = qk_;
    v = vk_;
    // |v|_inf <= |v|_2: one dot product clears the common case; NaN fails the comparison
    const double vv = vk_.squaredNorm();
    if (vv <= v_max_ * v_max_) return true;
    return vk_.allFinite() && vk_.cwiseAbs().maxCoeff() <= v_max_;
  }

  int substeps() const { return substeps_; }

 private:
  bp::object model_obj_, data_obj_, cms_obj_, cds_obj_, prox_obj_;  // keep the referents alive
  const Model& m_;
  Data& d_;
  const ConstraintModels& cms_;
  ConstraintDatas& cds_;
  pinocchio::ProximalSettings& prox_;
  Buffer q_, v_;
  Eigen::Index n_act_;
  Buffer tau_applied_, frame_pose_;
  double h_;
  int substeps_;
  int frame_id_;
  double v_max_;
  std::vector<int> idx_va_;
  Vector limit_, fv_, fc_;
  double vs_ = 1.0;
  Vector qk_, qn_, vk_, tau_full_, tau_;
};

}  // namespace

void export_plant_stepper() {
  bp::class_<PlantStepper, boost::noncopyable>(
      "PlantStepper",
      "One control period of the closed-chain plant (see parallel_dyn.native).",
      bp::init<bp::object, bp::object, bp::object, bp::object, bp::object, bp::object, bp::object,
               bp::object, bp::object, bp::list, double, int, int, double>(
          (bp::arg("model"), "data", "constraint_models", "constraint_datas", "prox", "q", "v",
           "tau_applied", "frame_pose", "actuated_v", "h", "substeps", "frame_id", "v_max")))
      .def("set_torque_limit", &PlantStepper::set_torque_limit, bp::arg("limit"))
      .def("set_friction", &PlantStepper::set_friction, (bp::arg("viscous"), "coulomb", "v_smooth"))
      .def("step", &PlantStepper::step, (bp::arg("tau_a"), bp::arg("record") = false))
      .add_property("substeps", &PlantStepper::substeps);
}

}  // namespace parallel_dyn
