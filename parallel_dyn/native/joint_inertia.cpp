// See joint_inertia.hpp.
#include "joint_inertia.hpp"

#include <pinocchio/algorithm/crba.hpp>

namespace parallel_dyn {

void joint_inertia_upper(const pinocchio::Model& model, pinocchio::Data& data,
                         const Eigen::Ref<const Eigen::VectorXd>& q) {
  pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
}

}  // namespace parallel_dyn
