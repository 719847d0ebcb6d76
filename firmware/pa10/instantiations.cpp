// Explicit instantiations: both scalar types are compiled with the firmware warnings, so a
// float-only (target) or double-only (test) problem in the templates cannot hide.
#include "firmware/pa10/decomposition.hpp"
#include "firmware/pa10/ik.hpp"
#include "firmware/pa10/kinematics.hpp"

namespace pa10 {
template void ComputeFrames<float>(const JointVec<float>&, Frames<float>*);
template void ComputeFrames<double>(const JointVec<double>&, Frames<double>*);
template void SymmetricEigen<float>(const EigenConfig<float>&, EigenState<float>*, const Mat7<float>&,
                                    SingularSystem<float>*);
template void SymmetricEigen<double>(const EigenConfig<double>&, EigenState<double>*, const Mat7<double>&,
                                     SingularSystem<double>*);
template void IkStep<float>(const IkConfig<float>&, IkState<float>*, const JointVec<float>&, const Twist<float>&,
                            IkResult<float>*, Jacobian<float>*);
template void IkStep<double>(const IkConfig<double>&, IkState<double>*, const JointVec<double>&,
                             const Twist<double>&, IkResult<double>*, Jacobian<double>*);
template float Manipulability<float>(const Jacobian<float>&);
template double Manipulability<double>(const Jacobian<double>&);
}  // namespace pa10
