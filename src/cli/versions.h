// The versions orosim was built with (and, for Simbody, runs with), for run provenance.
#pragma once
#include <nlohmann/json.hpp>

namespace orosim::cli {

nlohmann::ordered_json buildVersions();

}  // namespace orosim::cli
