// The recorder in double and IoError's out-of-line members
// (adastab/simulate/recorder.hpp): compiled once.
#include "adastab/simulate/recorder.hpp"

namespace adastab {
namespace simulate {

IoError::IoError(const std::string& path, const std::string& what)
    : std::runtime_error("adastab: cannot write '" + path + "': " + what), path_(path) {}
IoError::~IoError() = default;

template class Recorder<double>;

}  // namespace simulate
}  // namespace adastab
