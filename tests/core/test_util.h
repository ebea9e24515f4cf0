// Helpers shared by the core tests.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "src/core/element_shape.h"
#include "src/core/error.h"
#include "src/core/mesh.h"

namespace orosim::testing {

// The message of the InputError that f throws, or "<no InputError>".
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

// A fresh per-process temporary directory named after the test file.
inline std::string tmpDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("orosim_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

// Unit cube [0,1]^3, outward triangles; vertex index = x + 2y + 4z.
inline core::TriMesh unitCube() {
  core::TriMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.faces = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
             {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

// One cell of type t at its reference (natural) coordinates.
inline core::VolumeMesh referenceCell(core::CellType t) {
  core::VolumeMesh m;
  const Eigen::MatrixXd& r = core::referenceNodes(t);
  core::Cell c;
  c.type = t;
  for (int i = 0; i < r.rows(); ++i) {
    m.nodes.push_back(r.row(i).transpose());
    c.v[i] = i;
  }
  m.cells.push_back(c);
  return m;
}

}  // namespace orosim::testing
