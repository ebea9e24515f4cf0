#include "src/cli/versions.h"

#include <CGAL/version.h>
#include <Eigen/Core>
#include <IpoptConfig.h>
#include <cholmod.h>
#include <opencv2/core/version.hpp>
#include <simbody/internal/common.h>

#include <string>

namespace orosim::cli {

nlohmann::ordered_json buildVersions() {
  int ma = 0, mi = 0, bu = 0;
  SimTK_version_simbody(&ma, &mi, &bu);
  auto v3 = [](int a, int b, int c) { return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c); };
  return {{"orosim", OROSIM_VERSION},
          {"compiler", __VERSION__},
          {"simbody", v3(ma, mi, bu)},
          {"eigen", v3(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
          {"ipopt", IPOPT_VERSION},
          {"cholmod", v3(CHOLMOD_MAIN_VERSION, CHOLMOD_SUB_VERSION, CHOLMOD_SUBSUB_VERSION)},
          {"cgal", CGAL_VERSION_STR},
          {"opencv", CV_VERSION}};
}

}  // namespace orosim::cli
