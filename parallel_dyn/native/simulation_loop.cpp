// The simulator's loop in C++ (parallel_dyn/simulation/loop.py, which stays its definition).
//
// PlantStepper: one control period of the plant: zero-order-hold actuator torques, saturation, joint
// friction, Pinocchio's constrained forward dynamics (constraintDynamics with the model's Baumgarte
// terms) and semi-implicit Euler, for every substep. The same operations in the same order as the
// Python loop (v+ = v + h a, q+ = integrate(q, h v+), tau = tau_a - (Fv v + Fc tanh(v/vs))).
// ClosedLoop: the whole loop around it (sensors, a Law from laws.cpp, logs, divergence test) for
// segments of control periods. With set_projection, each period ends with the state moved onto the
// closure manifold (simulation/plant.py project_state, minimal-norm corrections).
//
// Both work on the caller's objects: the pinocchio Model, Data, constraint models/datas and
// ProximalSettings are the ones Python created (taken through Pinocchio's own boost.python
// converters, so a payload edited into the Model between segments is seen), and the state, the
// references and the logs are numpy arrays read and written in place (buffer protocol). The
// constraintDynamics call is the explicit instantiation of libpinocchio_default (VectorXd
// arguments), so the Pinocchio code that runs is the wheel's own.

#include "buffers.hpp"  // first: it includes Python.h

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/math.hpp>  // rpy::matrixToRpy

#include "law.hpp"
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
      efforts_.at(vk_, tau_);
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

// A 2-D float64 array (rows x cols, C order), held; None means "not given" (no rows).
class Rows {
 public:
  Rows(const bp::object& obj, Eigen::Index cols, const char* what, bool writable)
      : rows_(obj.is_none() ? 0 : bp::len(obj)), cols_(cols),
        buf_(obj.is_none() ? nullptr : new Buffer(obj, rows_ * cols, what, writable)) {}
  bool given() const { return buf_ != nullptr; }
  Eigen::Index rows() const { return rows_; }
  double* row(Eigen::Index i) { return buf_->map().data() + i * cols_; }

 private:
  Eigen::Index rows_, cols_;
  std::unique_ptr<Buffer> buf_;
};

// The simulator's whole control loop (parallel_dyn/simulation/loop.py) for a law that has a C++
// form: sensors, reference, law, plant, logging and the divergence test, for control periods
// [k0, k1). The same operations in the same order as the Python loop; Python keeps what runs
// between segments (payload changes, progress) and what cannot run here (callables, projection).
class ClosedLoop {
 public:
  // a: arrays by name (see parallel_dyn.simulation.engines.CompiledLoop), s: scalars.
  ClosedLoop(bp::object stepper, bp::object law, bp::dict a, bp::dict s)
      : stepper_obj_(stepper), law_obj_(law), p_(bp::extract<Stepper&>(stepper)()),
        law_(bp::extract<Law&>(law)()), n_(p_.n_act()),
        t_(a["t"], bp::len(a["t"]), "t", false), ref_qa_(a["ref_qa"], n_, "ref_qa", false),
        ref_va_(a["ref_va"], n_, "ref_va", false), ref_aa_(a["ref_aa"], n_, "ref_aa", false),
        tau_ff_(a["tau_ff"], n_, "tau_ff", false), noise_(a["noise"], n_, "noise", false),
        log_qa_(a["qa"], n_, "log qa", true), log_va_(a["va"], n_, "log va", true),
        log_qm_(a["qa_meas"], n_, "log qa_meas", true), log_vm_(a["va_meas"], n_, "log va_meas", true),
        log_tau_(a["tau"], n_, "log tau", true), n_task_(bp::extract<int>(s["n_task"])),
        log_x_(a["x"], n_task_, "log x", true), log_q_(a["q"], p_.nq(), "log q", true),
        log_v_(a["v"], p_.nv(), "log v", true), q_snap_(a["q_snap"], p_.nq(), "q_snap", true),
        res_(a["resolution"], n_, "resolution", false), qm_prev_(a["qm_prev"], n_, "qm_prev", true),
        vm_(a["vm"], n_, "vm", true),
        dt_(bp::extract<double>(s["dt"])), alpha_(bp::extract<double>(s["alpha"])),
        difference_(bp::extract<bool>(s["difference"])), quantize_(bp::extract<bool>(s["quantize"])),
        log_every_(bp::extract<int>(s["log_every"])), snap_every_(bp::extract<int>(s["snap_every"])),
        qm_(n_), qa_(n_), va_(n_) {
    const Eigen::Index N = t_.map().size();
    if (law_.n() != n_) throw std::invalid_argument("law and plant differ in number of actuators");
    if (ref_qa_.rows() != N || ref_va_.rows() != N || ref_aa_.rows() != N)
      throw std::invalid_argument("reference arrays must have one row per control period");
    if (tau_ff_.given() && tau_ff_.rows() != N) throw std::invalid_argument("tau_ff: one row per period");
    if (law_.needs_feedforward() && !tau_ff_.given())
      throw std::invalid_argument("this law needs the reference's precomputed tau_ff");
    if (noise_.given() && noise_.rows() != N) throw std::invalid_argument("noise: one row per period");
    const Eigen::Index n_log = (N + log_every_ - 1) / log_every_;
    if (log_qa_.rows() != n_log || log_va_.rows() != n_log || log_qm_.rows() != n_log ||
        log_vm_.rows() != n_log || log_tau_.rows() != n_log || log_x_.rows() != n_log)
      throw std::invalid_argument("log arrays must have one row per logged period");
    if (log_q_.given() && (log_q_.rows() != n_log || log_v_.rows() != n_log))
      throw std::invalid_argument("log q, v: one row per logged period");
    if (q_snap_.rows() != (n_log + snap_every_ - 1) / snap_every_)
      throw std::invalid_argument("q_snap: one row per snap_every logged periods");
    bp::list sig = bp::extract<bp::list>(a["signals"]);  // [(source array, log array), ...]
    for (long i = 0; i < bp::len(sig); ++i) {
      bp::object src = sig[i][0], dst = sig[i][1];
      const Eigen::Index total = bp::extract<long>(src.attr("size"));  // a numpy array, maybe 2-D
      sig_src_.emplace_back(new Buffer(src, total, "signal", false));
      sig_dst_.emplace_back(new Rows(dst, total, "signal log", true));
      if (sig_dst_.back()->rows() != n_log) throw std::invalid_argument("signal log: one row per logged period");
    }
    bp::list pos = bp::extract<bp::list>(s["task_pos"]), rot = bp::extract<bp::list>(s["task_rot"]),
             jnt = bp::extract<bp::list>(s["task_joint"]);  // [(out, src[, scale]), ...]
    for (long i = 0; i < bp::len(pos); ++i) task_pos_.push_back({bp::extract<int>(pos[i][0]), bp::extract<int>(pos[i][1])});
    for (long i = 0; i < bp::len(rot); ++i) task_rot_.push_back({bp::extract<int>(rot[i][0]), bp::extract<int>(rot[i][1])});
    for (long i = 0; i < bp::len(jnt); ++i)
      task_joint_.push_back({bp::extract<int>(jnt[i][0]), bp::extract<int>(jnt[i][1]), bp::extract<double>(jnt[i][2])});
    bp::list iqa = bp::extract<bp::list>(s["idx_qa"]), iva = bp::extract<bp::list>(s["idx_va"]);
    for (long i = 0; i < n_; ++i) {
      idx_qa_.push_back(bp::extract<int>(iqa[i]));
      idx_va_.push_back(bp::extract<int>(iva[i]));
    }
    for (int i : idx_qa_) if (i < 0 || i >= p_.nq()) throw std::invalid_argument("idx_qa out of range");
    for (int i : idx_va_) if (i < 0 || i >= p_.nv()) throw std::invalid_argument("idx_va out of range");
    for (auto& j : task_joint_) if (j.src < 0 || j.src >= p_.nq()) throw std::invalid_argument("task joint out of range");
  }

  // Periods k0 <= k < k1. Returns -1, or the period at whose end the state diverged.
  long run(long k0, long k1) {
    const Eigen::Index N = t_.map().size();
    if (k0 < 0 || k1 > N || k0 > k1) throw std::invalid_argument("run: need 0 <= k0 <= k1 <= len(t)");
    Map q = p_.q(), v = p_.v(), qm_prev = qm_prev_.map(), vm = vm_.map(), res = res_.map();
    const double* t = t_.map().data();
    for (long k = k0; k < k1; ++k) {
      if ((k - k0) % 1024 == 1023 && PyErr_CheckSignals() != 0) bp::throw_error_already_set();  // Ctrl-C
      // --- sensors (simulation/sensors.py: Encoders.measure and .velocity)
      for (Eigen::Index i = 0; i < n_; ++i) {
        qa_[i] = q[idx_qa_[i]];
        va_[i] = v[idx_va_[i]];
        double qm = noise_.given() ? qa_[i] + noise_.row(k)[i] : qa_[i];
        if (quantize_ && res[i] > 0) qm = std::nearbyint(qm / res[i]) * res[i];
        qm_[i] = qm;
      }
      if (difference_)
        for (Eigen::Index i = 0; i < n_; ++i) vm[i] += alpha_ * ((qm_[i] - qm_prev[i]) / dt_ - vm[i]);
      else
        vm = va_;
      qm_prev = qm_;
      // --- law (zero-order hold over the period)
      law_.observe(k, q.data(), v.data());
      const double* tau = law_.compute(t[k], qm_.data(), vm.data(), ref_qa_.row(k), ref_va_.row(k),
                                       ref_aa_.row(k), tau_ff_.given() ? tau_ff_.row(k) : nullptr);
      // --- log (state at the start of the period)
      const bool logging = k % log_every_ == 0;
      const long i = k / log_every_;
      if (logging) {
        std::copy_n(qa_.data(), n_, log_qa_.row(i));
        std::copy_n(va_.data(), n_, log_va_.row(i));
        std::copy_n(qm_.data(), n_, log_qm_.row(i));
        std::copy_n(vm.data(), n_, log_vm_.row(i));
        if (log_q_.given()) {
          std::copy_n(q.data(), q.size(), log_q_.row(i));
          std::copy_n(v.data(), v.size(), log_v_.row(i));
        }
        if (i % snap_every_ == 0) std::copy_n(q.data(), q.size(), q_snap_.row(i / snap_every_));
        for (size_t j = 0; j < sig_src_.size(); ++j) {
          Map src = sig_src_[j]->map();
          std::copy_n(src.data(), src.size(), sig_dst_[j]->row(i));
        }
        double* x = log_x_.row(i);
        for (auto& jt : task_joint_) x[jt.out] = jt.scale * q[jt.src];
      }
      // --- plant
      const bool ok = p_.advance(tau, logging);
      if (logging) {
        std::copy_n(p_.tau_applied().data(), n_, log_tau_.row(i));
        Map pose = p_.frame_pose();
        double* x = log_x_.row(i);
        for (auto& tp : task_pos_) x[tp.out] = pose[tp.src];
        if (!task_rot_.empty()) {
          Eigen::Matrix3d R;
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) R(r, c) = pose[3 + 3 * r + c];
          const Eigen::Vector3d rpy = pinocchio::rpy::matrixToRpy(R);
          for (auto& tr : task_rot_) x[tr.out] = rpy[tr.src];
        }
      }
      if (!ok) return k;
    }
    return -1;
  }

 private:
  struct Pick { int out, src; };
  struct Scaled { int out, src; double scale; };
  bp::object stepper_obj_, law_obj_;  // keep the referents alive
  Stepper& p_;
  Law& law_;
  Eigen::Index n_;
  Buffer t_;
  Rows ref_qa_, ref_va_, ref_aa_, tau_ff_, noise_, log_qa_, log_va_, log_qm_, log_vm_, log_tau_;
  int n_task_;
  Rows log_x_, log_q_, log_v_, q_snap_;
  Buffer res_, qm_prev_, vm_;
  double dt_, alpha_;
  bool difference_, quantize_;
  int log_every_, snap_every_;
  Vector qm_, qa_, va_;
  std::vector<int> idx_qa_, idx_va_;
  std::vector<Pick> task_pos_, task_rot_;
  std::vector<Scaled> task_joint_;
  std::vector<std::unique_ptr<Buffer>> sig_src_;
  std::vector<std::unique_ptr<Rows>> sig_dst_;
};

}  // namespace

void export_plant_stepper() {
  bp::class_<Stepper, boost::noncopyable>("Stepper", "A plant the compiled loop steps (see stepper.hpp).", bp::no_init);
  bp::class_<EffortStepper, bp::bases<Stepper>, boost::noncopyable>(
      "EffortStepper", "A plant with saturated actuator efforts and joint friction (see stepper.hpp).", bp::no_init)
      .def("set_torque_limit", &EffortStepper::set_torque_limit, bp::arg("limit"))
      .def("set_friction", &EffortStepper::set_friction, (bp::arg("viscous"), "coulomb", "v_smooth"))
      .def("step", &EffortStepper::step, (bp::arg("tau_a"), bp::arg("record") = false));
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
  bp::class_<ClosedLoop, boost::noncopyable>(
      "ClosedLoop", "The simulator's control loop for a law with a C++ form (see parallel_dyn.simulation).",
      bp::init<bp::object, bp::object, bp::dict, bp::dict>((bp::arg("stepper"), "law", "arrays", "scalars")))
      .def("run", &ClosedLoop::run, (bp::arg("k0"), "k1"));
}

}  // namespace parallel_dyn
