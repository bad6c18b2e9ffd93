// The plane frame in double (adastab/structures/frame2d.hpp): compiled once.
#include "adastab/structures/frame2d.hpp"

namespace adastab {
namespace structures {

template struct RayleighCoefficients<double>;
template class Frame2d<double>;

}  // namespace structures
}  // namespace adastab
