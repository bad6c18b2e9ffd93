// The exception types' out-of-line members: one home for their vtables and
// type_info, so that a throw in the library is caught by type in a consumer
// (shared builds included).
#include "adastab/core/error.hpp"

#include <sstream>
#include <utility>

namespace adastab {

InvalidArgument::InvalidArgument(std::string argument, const std::string& condition)
    : std::invalid_argument("adastab: argument '" + argument + "' " + condition),
      argument_(std::move(argument)) {}

InvalidArgument::~InvalidArgument() = default;
DimensionError::~DimensionError() = default;
NotWellPosedError::~NotWellPosedError() = default;

namespace {
// Three significant digits in any magnitude: std::to_string's fixed format
// printed a residual of 2.5e-16 as "0.000000".
std::string residual_text(double r) {
  std::ostringstream s;
  s.precision(3);
  s << r;
  return s.str();
}
}  // namespace

NumericalError::NumericalError(const std::string& what, double residual, int iterations)
    : std::runtime_error("adastab: " + what +
                         (residual >= 0.0 ? " (relative residual " + residual_text(residual) + ")" : std::string())),
      residual_(residual),
      iterations_(iterations) {}

NumericalError::~NumericalError() = default;

IoError::IoError(const std::string& path, const std::string& what)
    : std::runtime_error("adastab: file '" + path + "': " + what), path_(path) {}
IoError::~IoError() = default;

CvodeError::CvodeError(const std::string& what, int flag) : NumericalError(what), flag_(flag) {}
CvodeError::~CvodeError() = default;

}  // namespace adastab
