// The beam-column element matrices in double (adastab/structures/beam_column.hpp).
#include "adastab/structures/beam_column.hpp"

namespace adastab {
namespace structures {

namespace detail {

std::string section_label(const std::string& name) {
  return name.empty() ? std::string("section") : "section '" + name + "'";
}

template void check_section<double>(const BeamSection<double>&);
template void check_length<double>(double);

}  // namespace detail

template Matrix6<double> beam_column_local_stiffness<double>(const BeamSection<double>&, double);
template Matrix6<double> beam_column_local_mass<double>(const BeamSection<double>&, double, MassMatrixKind);
template Matrix6<double> beam_column_rotation<double>(double, double, double, double);
template Matrix6<double> beam_column_global_stiffness<double>(const BeamSection<double>&, double, double, double,
                                                              double);
template Matrix6<double> beam_column_global_mass<double>(const BeamSection<double>&, double, double, double,
                                                         double, MassMatrixKind);

}  // namespace structures
}  // namespace adastab
