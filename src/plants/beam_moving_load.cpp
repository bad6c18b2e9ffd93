// The beam under a moving load (plants/beam_moving_load.hpp, thesis Sec. 5.3):
// the double instantiations, the name parsers and the thesis' Tables 5.13-5.14.
#include "adastab/plants/beam_moving_load.hpp"

#include <limits>
#include <string>

#include "adastab/core/error.hpp"

namespace adastab {
namespace plants {

template std::vector<double> support_fractions<double>(SupportLayout);
template struct BeamParameters<double>;
template class BeamMovingLoad<double>;
template class LoadMotion<double>;

const char* to_string(SupportLayout s) noexcept {
  switch (s) {
    case SupportLayout::staggered: return "staggered";
    case SupportLayout::equidistant: return "equidistant";
    case SupportLayout::table_literal: return "table_literal";
  }
  return "unknown";
}

SupportLayout support_layout_from_string(const std::string& name) {
  for (SupportLayout s : {SupportLayout::staggered, SupportLayout::equidistant, SupportLayout::table_literal})
    if (name == to_string(s)) return s;
  throw InvalidArgument("layout", "must be one of staggered, equidistant, table_literal (got '" + name + "')");
}

const char* to_string(BeamScenario s) noexcept {
  switch (s) {
    case BeamScenario::accelerating: return "accelerating";
    case BeamScenario::constant_speed: return "constant_speed";
    case BeamScenario::decelerating_stop: return "decelerating_stop";
    case BeamScenario::stop_and_go: return "stop_and_go";
  }
  return "unknown";
}

std::array<BeamScenario, 4> all_beam_scenarios() noexcept {
  return {BeamScenario::accelerating, BeamScenario::constant_speed, BeamScenario::decelerating_stop,
          BeamScenario::stop_and_go};
}

BeamScenario beam_scenario_from_string(const std::string& name) {
  for (BeamScenario s : all_beam_scenarios())
    if (name == to_string(s)) return s;
  throw InvalidArgument("scenario",
                        "must be one of accelerating, constant_speed, decelerating_stop, stop_and_go (got '" +
                            name + "')");
}

std::array<BeamThesisHorizon, 4> beam_thesis_table_5_13() {
  return {{{BeamScenario::accelerating, 1.14, 12.0, 12.0},
           {BeamScenario::constant_speed, 0.74, 9.23, 9.23},
           {BeamScenario::decelerating_stop, 0.69, std::numeric_limits<double>::quiet_NaN(), 25.0},
           {BeamScenario::stop_and_go, 0.69, 21.0, 30.0}}};
}

std::array<BeamThesisResult, 4> beam_thesis_table_5_14() {
  return {{{BeamScenario::accelerating, 1.985, 1.073, 1.000},
           {BeamScenario::constant_speed, 2.476, 1.071, 1.000},
           {BeamScenario::decelerating_stop, 1.434, 1.127, 1.000},
           {BeamScenario::stop_and_go, 3.008, 1.185, 1.000}}};
}

BeamThesisAverage beam_thesis_table_5_14_average() { return {2.226, 1.114, 1.000}; }

}  // namespace plants
}  // namespace adastab
