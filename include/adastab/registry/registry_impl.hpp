#pragma once
// Out-of-class member definitions of ControlProblem and ControllerRegistry (registry.hpp).
#include "adastab/registry/registry.hpp"

#include <utility>

namespace adastab {

template <typename Scalar>
template <typename Options>
Options ControlProblem<Scalar>::options_for(const std::string& controller) const {
  const auto it = options.find(controller);
  if (it == options.end() || !it->second.has_value()) return Options{};
  if (const Options* o = std::any_cast<Options>(&it->second)) return *o;
  throw InvalidArgument("problem.options[\"" + controller + "\"]",
                        "holds another type than the option block of controller '" + controller + "'");
}

template <typename Scalar, typename Problem>
void ControllerRegistry<Scalar, Problem>::add(const std::string& name, Factory factory, std::string description) {
  if (name.empty()) throw InvalidArgument("name", "must not be empty");
  if (!factory) throw InvalidArgument("factory", "must be callable");
  entries_[name] = Entry{std::move(factory), std::move(description)};
}

template <typename Scalar, typename Problem>
auto ControllerRegistry<Scalar, Problem>::names() const -> std::vector<std::string> {
  std::vector<std::string> v;
  for (const auto& e : entries_) v.push_back(e.first);
  return v;
}

template <typename Scalar, typename Problem>
auto ControllerRegistry<Scalar, Problem>::description(const std::string& name) const -> const std::string& {
  return find(name).description;
}

template <typename Scalar, typename Problem>
auto ControllerRegistry<Scalar, Problem>::create(const std::string& name, const Problem& problem) const
    -> std::unique_ptr<Controller> {
  return find(name).factory(problem);
}

template <typename Scalar, typename Problem>
auto ControllerRegistry<Scalar, Problem>::find(const std::string& name) const -> const Entry& {
  const auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& e : entries_) known += (known.empty() ? "" : ", ") + e.first;
    throw InvalidArgument("name", "unknown controller '" + name + "' (known: " + known + ")");
  }
  return it->second;
}

}  // namespace adastab
