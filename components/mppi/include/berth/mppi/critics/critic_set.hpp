// The cost terms of a profile, in evaluation order. Adding a term: a file in critics/ and a line
// in makeCritics().
#pragma once

#include "berth/mppi/critics/critic.hpp"

#include <memory>
#include <vector>

namespace berth::mppi {

/// Builds and initialises every term from `critics.<name>.*`.
std::vector<std::shared_ptr<const Critic>> makeCritics(params::Parameters& p, Profile profile);

}  // namespace berth::mppi
