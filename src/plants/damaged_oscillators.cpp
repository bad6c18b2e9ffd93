// The damaged oscillators of thesis Sec. 5.4 (plants/damaged_oscillators.hpp):
// the double instantiations and the thesis' reported figures.
#include "adastab/plants/damaged_oscillators.hpp"

namespace adastab {
namespace plants {

template struct OscillatorParameters<double>;
template class DamagedOscillators<double>;

OscillatorThesisResults oscillator_thesis_results() { return {}; }

}  // namespace plants
}  // namespace adastab
