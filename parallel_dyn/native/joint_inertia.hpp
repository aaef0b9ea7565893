// pinocchio::crba behind one compiled function: the pin wheel has no explicit instantiation of it, and
// instantiating it costs every source that calls it about 40 s of compile time (joint_inertia.cpp
// compiles it once).
#pragma once

#include <Eigen/Core>

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

namespace parallel_dyn {

// The joint-space inertia at q into data.M's upper triangle (pinocchio::crba, LOCAL convention).
void joint_inertia_upper(const pinocchio::Model& model, pinocchio::Data& data,
                         const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace parallel_dyn
