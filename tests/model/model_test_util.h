// Shared by the coupled-model tests: the checked-in template model, loaded once, and an
// activation vector from exciter names.
#pragma once
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "src/core/model_loader.h"
#include "src/model/coupled_model.h"

namespace orosim::modeltest {

inline const core::LoadedModel& templateModel() {
  static const core::LoadedModel L = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  return L;
}

// Every exciter 0 except the named ones (a name that is not an exciter fails the test).
inline std::vector<double> activation(const model::CoupledModel& m, const std::vector<std::pair<std::string, double>>& on) {
  std::vector<double> a(m.exciters().size(), 0.0);
  for (const auto& [name, v] : on) {
    const int k = m.exciters().index(name);
    EXPECT_GE(k, 0) << name;
    if (k >= 0) a[k] = v;
  }
  return a;
}

}  // namespace orosim::modeltest
