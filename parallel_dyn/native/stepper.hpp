// A plant that the compiled closed loop (simulation_loop.cpp ClosedLoop) steps one control period at
// a time: the closed-chain PlantStepper (constraintDynamics), or a reduced-coordinate plant.
#pragma once

#include <Eigen/Core>

namespace parallel_dyn {

class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual Eigen::Index nq() const = 0;
  virtual Eigen::Index nv() const = 0;
  virtual Eigen::Index n_act() const = 0;
  // The state (nq, nv), the saturated efforts of the last period (n_act) and the task frame's pose at
  // the start of the last recorded period (translation, then the row-major rotation: 12 values).
  virtual Eigen::Map<Eigen::VectorXd> q() = 0;
  virtual Eigen::Map<Eigen::VectorXd> v() = 0;
  virtual Eigen::Map<Eigen::VectorXd> tau_applied() = 0;
  virtual Eigen::Map<Eigen::VectorXd> frame_pose() = 0;
  // One control period with tau_a (n_act) held; false when the state diverged.
  virtual bool advance(const double* tau_a, bool record) = 0;
};

}  // namespace parallel_dyn
