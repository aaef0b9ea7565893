// Pinocchio's initConstraintDynamics and constraintDynamics, declared without their definitions.
//
// pin's libpinocchio_default holds them explicitly instantiated for the default scalar, VectorXd
// arguments and std::vector of RigidConstraintModel/Data (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION).
// Pinocchio's own header defines them inline, and an explicit instantiation declaration does not stop
// the implicit instantiation of an inline function: including it costs about a CPU minute of template
// work per build for a call the library already holds. Declared here (same signature, so the same
// symbol), the calls link to the library's instances. A signature that drifts in another Pinocchio
// version fails at load with the missing symbol named (the import of `_closed_chain` raises ImportError naming it, which native.load reports).
#pragma once

#include <vector>

#include <Eigen/Core>

#include <pinocchio/multibody/model.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/algorithm/contact-info.hpp>
#include <pinocchio/algorithm/proximal.hpp>

namespace pinocchio {

template <typename Scalar, int Options, template <typename, int> class JointCollectionTpl, class ConstraintModel,
          class ConstraintModelAllocator, class ConstraintData, class ConstraintDataAllocator>
void initConstraintDynamics(const ModelTpl<Scalar, Options, JointCollectionTpl>& model,
                            DataTpl<Scalar, Options, JointCollectionTpl>& data,
                            const std::vector<ConstraintModel, ConstraintModelAllocator>& contact_models,
                            const std::vector<ConstraintData, ConstraintDataAllocator>& contact_datas);

template <typename Scalar, int Options, template <typename, int> class JointCollectionTpl, typename ConfigVectorType,
          typename TangentVectorType1, typename TangentVectorType2, class ConstraintModelAllocator,
          class ConstraintDataAllocator>
const typename DataTpl<Scalar, Options, JointCollectionTpl>::TangentVectorType& constraintDynamics(
    const ModelTpl<Scalar, Options, JointCollectionTpl>& model, DataTpl<Scalar, Options, JointCollectionTpl>& data,
    const Eigen::MatrixBase<ConfigVectorType>& q, const Eigen::MatrixBase<TangentVectorType1>& v,
    const Eigen::MatrixBase<TangentVectorType2>& tau,
    const std::vector<RigidConstraintModelTpl<Scalar, Options>, ConstraintModelAllocator>& contact_models,
    std::vector<RigidConstraintDataTpl<Scalar, Options>, ConstraintDataAllocator>& contact_datas,
    ProximalSettingsTpl<Scalar>& settings);

}  // namespace pinocchio
