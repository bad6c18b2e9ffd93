// The double instantiation of EstimatedStateFeedback (declared extern template
// in the header).
#include "adastab/control/estimated_state_feedback.hpp"

namespace adastab {
namespace control {

template class EstimatedStateFeedback<double>;

}  // namespace control
}  // namespace adastab
