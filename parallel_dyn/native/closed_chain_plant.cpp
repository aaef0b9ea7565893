// The closed-chain plant in C++: one control period of Pinocchio's constrained forward dynamics
// (parallel_dyn/simulation/plant.py and loop.py stay its definition).
//
// PlantStepper: zero-order-hold actuator torques, saturation, joint friction, constraintDynamics with
// the model's Baumgarte terms and semi-implicit Euler, for every substep. The same operations in the
// same order as the Python loop (v+ = v + h a, q+ = integrate(q, h v+), tau = tau_a - (Fv v + Fc
// tanh(v/vs))). With set_projection, each period ends with the state moved onto the closure manifold
// (simulation/plant.py project_state, minimal-norm corrections).
//
// It works on the caller's objects: the pinocchio Model, Data, constraint models/datas and
// ProximalSettings are the ones Python created (taken through Pinocchio's own boost.python
// converters, so a payload edited into the Model between segments is seen), and the state is numpy
// arrays read and written in place (buffer protocol). Its own module because it takes about a CPU
// minute to compile (constraintDynamics itself is linked from libpinocchio_default, see
// constraint_dynamics_decl.hpp), which a job on the reduced plants never needs.

#include "buffers.hpp"  // first: it includes Python.h

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

#include "constraint_dynamics_decl.hpp"  // constraintDynamics from libpinocchio_default
#include "stepper.hpp"

namespace parallel_dyn {
namespace {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Vector = Eigen::VectorXd;
using ConstraintModels = std::vector<pinocchio::RigidConstraintModel>;
using ConstraintDatas = std::vector<pinocchio::RigidConstraintData>;
using Matrix = Eigen::MatrixXd;

// Closure residual r (nc) and Jacobian J = dr/dv (nc x nv) at q of spherical closures (CONTACT_3D):
// r = R_1^T (p_2 - p_1), anchor 2's position minus anchor 1's in anchor 1's frame (closure.py's
// convention); J = R_1^T (J_2(p_2) - J_1(p_1) + [p_2 - p_1]x J_1,ang), J_k(p) the world-aligned linear
// Jacobian of the point p on joint k's body. Uses d's joint placements and Jacobians.
void closure_residual_jacobian(const Model& m, Data& d, const ConstraintModels& cms, const Vector& q, Vector& r,
                               Matrix& J, Matrix& Jk) {
  pinocchio::computeJointJacobians(m, d, q);
  const Eigen::Index nc = 3 * static_cast<Eigen::Index>(cms.size());
  r.resize(nc);
  J.setZero(nc, m.nv);
  Jk.resize(6, m.nv);
  for (size_t k = 0; k < cms.size(); ++k) {
    const auto& cm = cms[k];
    if (cm.type != pinocchio::CONTACT_3D) throw std::invalid_argument("projection: only spherical closures (3-D)");
    const pinocchio::SE3 oM1 = d.oMi[cm.joint1_id] * cm.joint1_placement;
    const Eigen::Vector3d p1 = oM1.translation(), p2 = d.oMi[cm.joint2_id].act(cm.joint2_placement.translation());
    const Eigen::Vector3d dp = p2 - p1;
    const Eigen::Matrix3d R1t = oM1.rotation().transpose();
    r.segment<3>(3 * k) = R1t * dp;
    auto rows = J.middleRows<3>(3 * k);
    Jk.setZero();
    pinocchio::getJointJacobian(m, d, cm.joint2_id, pinocchio::LOCAL_WORLD_ALIGNED, Jk);
    rows = R1t * (Jk.topRows<3>() - pinocchio::skew(Eigen::Vector3d(p2 - d.oMi[cm.joint2_id].translation())) *
                                      Jk.bottomRows<3>());
    Jk.setZero();
    pinocchio::getJointJacobian(m, d, cm.joint1_id, pinocchio::LOCAL_WORLD_ALIGNED, Jk);
    rows -= R1t * (Jk.topRows<3>() - pinocchio::skew(Eigen::Vector3d(p1 - d.oMi[cm.joint1_id].translation())) *
                                       Jk.bottomRows<3>());
    rows += R1t * pinocchio::skew(dp) * Jk.bottomRows<3>();
  }
}

// x = J^+ b, the minimal-norm solution (J of full row rank: J^T (J J^T)^-1 b; otherwise by a complete
// orthogonal decomposition with lstsq's relative threshold 1e-10).
Vector min_norm_solve(const Matrix& J, const Vector& b) {
  Eigen::LLT<Matrix> llt(J * J.transpose());
  if (llt.info() == Eigen::Success) return J.transpose() * llt.solve(b);
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(J);
  cod.setThreshold(1e-10);
  return cod.solve(b);
}

class PlantStepper : public EffortStepper {
 public:
  // q (nq), v (nv): the state, updated in place by step(). tau_applied (n_act): the saturated
  // torque of the last step. frame_pose (12): translation then row-major rotation of frame
  // `frame_id` at the start of the last recorded period (world frame).
  PlantStepper(bp::object model, bp::object data, bp::object cms, bp::object cds, bp::object prox,
               bp::object q, bp::object v, bp::object tau_applied, bp::object frame_pose,
               bp::list actuated_v, double h, int substeps, int frame_id, double v_max)
      : EffortStepper(q, v, tau_applied, frame_pose, bp::extract<const Model&>(model)().nq,
                      bp::extract<const Model&>(model)().nv, actuated_v),
        model_obj_(model), data_obj_(data), cms_obj_(cms), cds_obj_(cds), prox_obj_(prox),
        m_(bp::extract<const Model&>(model)()), d_(bp::extract<Data&>(data)()),
        cms_(bp::extract<const ConstraintModels&>(cms)()), cds_(bp::extract<ConstraintDatas&>(cds)()),
        prox_(bp::extract<pinocchio::ProximalSettings&>(prox)()),
        h_(h), substeps_(substeps), frame_id_(frame_id), v_max_(v_max),
        qk_(m_.nq), qn_(m_.nq), vk_(m_.nv), tau_(m_.nv) {
    if (substeps < 1) throw std::invalid_argument("substeps must be >= 1");
    if (!(h > 0)) throw std::invalid_argument("h must be > 0");
    if (frame_id < 0 || frame_id >= static_cast<int>(m_.nframes))
      throw std::invalid_argument("frame_id " + std::to_string(frame_id) + " is not a frame of the model");
    if (cms_.size() != cds_.size())
      throw std::invalid_argument("constraint models and datas differ in number");
    // constraintDynamics reads the sizes that this sets up in d; uninitialized, it reads garbage
    pinocchio::initConstraintDynamics(m_, d_, cms_, cds_);
  }

  // End every period by moving (q, v) to the nearest closure-consistent state: `iterations`
  // minimal-norm position corrections, then v -= J^+ J v (simulation/plant.py project_state); 0: off.
  void set_projection(int iterations) {
    if (iterations < 0) throw std::invalid_argument("projection iterations must be >= 0");
    if (iterations > 0 && !proj_data_) proj_data_.reset(new Data(m_));
    project_iterations_ = iterations;
  }

  // The closure residual and Jacobian at q, as the projection computes them (for tests).
  bp::tuple closure_residual_jacobian_at(bp::object q_in, bp::object r_out, bp::object J_out) {
    Input qi(q_in, m_.nq, "q");
    Vector q = *qi, r;
    Matrix J, Jk;
    if (!proj_data_) proj_data_.reset(new Data(m_));
    closure_residual_jacobian(m_, *proj_data_, cms_, q, r, J, Jk);
    Buffer rb(r_out, r.size(), "r", true), Jb(J_out, J.size(), "J", true);
    rb.map() = r;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(Jb.map().data(), J.rows(),
                                                                                       J.cols()) = J;
    return bp::make_tuple(r.size(), J.cols());
  }

  // One control period (EffortStepper::step): tau_a held over `substeps` integration steps of h; false
  // when v is non-finite or |v|_inf > v_max at the end (the state is left as computed, for the caller's
  // message).
  bool advance(const double* tau_a, bool record) override {
    efforts_.hold(tau_a, tau_applied_.map());
    Map q = q_.map(), v = v_.map();
    qk_ = q;
    vk_ = v;
    for (int s = 0; s < substeps_; ++s) {
      efforts_.at(qk_, vk_, tau_);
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
    const bool ok = within_speed(vk_, v_max_);
    if (ok && project_iterations_ > 0) project();
    q = qk_;
    v = vk_;
    return ok;
  }

  // project_state on (qk_, vk_)
  void project() {
    for (int it = 0; it < project_iterations_; ++it) {
      closure_residual_jacobian(m_, *proj_data_, cms_, qk_, pr_, pJ_, pJk_);
      pinocchio::integrate(m_, qk_, -min_norm_solve(pJ_, pr_), qn_);
      qk_.swap(qn_);
    }
    closure_residual_jacobian(m_, *proj_data_, cms_, qk_, pr_, pJ_, pJk_);
    vk_ -= min_norm_solve(pJ_, pJ_ * vk_);
  }

  // (Pinocchio's own time for one bare step: constraintDynamics + integrate, measured in C++)
  double bare_step_seconds(int repeat) {
    Vector q = q_.map(), v = v_.map(), tau = Vector::Zero(m_.nv), qn(m_.nq);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeat; ++i) {
      const Vector& a = pinocchio::constraintDynamics(m_, d_, q, v, tau, cms_, cds_, prox_);
      pinocchio::integrate(m_, q, h_ * (v + h_ * a), qn);
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeat;
  }

 private:
  bp::object model_obj_, data_obj_, cms_obj_, cds_obj_, prox_obj_;  // keep the referents alive
  const Model& m_;
  Data& d_;
  const ConstraintModels& cms_;
  ConstraintDatas& cds_;
  pinocchio::ProximalSettings& prox_;
  double h_;
  int substeps_;
  int frame_id_;
  double v_max_;
  Vector qk_, qn_, vk_, tau_;
  int project_iterations_ = 0;
  std::unique_ptr<Data> proj_data_;  // the projection's own kinematics (d_ holds the last substep's)
  Vector pr_;
  Matrix pJ_, pJk_;
};
}  // namespace

void export_closed_chain_plant() {
  bp::class_<PlantStepper, bp::bases<EffortStepper>, boost::noncopyable>(
      "PlantStepper",
      "One control period of the closed-chain plant (see parallel_dyn.native).",
      bp::init<bp::object, bp::object, bp::object, bp::object, bp::object, bp::object, bp::object,
               bp::object, bp::object, bp::list, double, int, int, double>(
          (bp::arg("model"), "data", "constraint_models", "constraint_datas", "prox", "q", "v",
           "tau_applied", "frame_pose", "actuated_v", "h", "substeps", "frame_id", "v_max")))
      .def("set_projection", &PlantStepper::set_projection, bp::arg("iterations"),
           "End every period on the closure manifold (iterations position corrections; 0: off).")
      .def("closure_residual_jacobian", &PlantStepper::closure_residual_jacobian_at,
           (bp::arg("q"), "r_out", "J_out"), "The projection's closure residual and Jacobian (row-major J) at q.")
      .def("bare_step_seconds", &PlantStepper::bare_step_seconds, bp::arg("repeat"),
           "Mean wall time [s] of constraintDynamics + integrate called from C++ at the current state.");
}

}  // namespace parallel_dyn

// Its own module (parallel_dyn.native.CLOSED_CHAIN, loaded when a run first asks for the closed-chain
// plant): the EffortStepper base is the core module's class, loaded first.
BOOST_PYTHON_MODULE(_closed_chain) { parallel_dyn::export_closed_chain_plant(); }
