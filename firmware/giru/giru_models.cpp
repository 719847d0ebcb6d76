// Explicit instantiations: both scalar types are compiled here with the firmware's strict
// warnings (float for the controller, double for tests and the plant).
#include "firmware/giru/giru_dynamics.hpp"
#include "firmware/giru/giru_kinematics.hpp"

namespace giru {

template class Dynamics<float>;
template class Dynamics<double>;

template Frame<float> ForwardGeometric<float>(const float q[kDof]);
template Frame<double> ForwardGeometric<double>(const double q[kDof]);
template IkStatus InverseGeometric<float>(const float p[3], IkSolutions<float>* out);
template IkStatus InverseGeometric<double>(const double p[3], IkSolutions<double>* out);
template int NearestSolution<float>(const IkSolutions<float>& s, const float q_ref[3],
                                    bool respect_limits, float q_out[3]);
template int NearestSolution<double>(const IkSolutions<double>& s, const double q_ref[3],
                                     bool respect_limits, double q_out[3]);
template void Position<float>(const float q[3], float p[3]);
template void Position<double>(const double q[3], double p[3]);

}  // namespace giru
