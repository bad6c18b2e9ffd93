// The double instantiation of the multi-channel identifier (multi_channel.hpp).
#include "adastab/identify/multi_channel.hpp"

namespace adastab {
namespace identify {
template class MultiChannelArIdentifier<double>;
}  // namespace identify
}  // namespace adastab
