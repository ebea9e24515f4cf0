// Surface readers/writers: exact round trips, hand-made files (including a byte-level binary
// STL and a big-endian PLY), known volumes, error messages, and the ArtiSynth reference surfaces.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "src/core/error.h"
#include "tests/core/test_util.h"
#include "src/core/io_surface.h"
#include "src/core/surface_ops.h"

namespace fs = std::filesystem;
using namespace orosim;
using namespace orosim::core;
using orosim::testing::errorOf;

namespace {

std::string tmpDir() { return orosim::testing::tmpDir("io_surface"); }

using orosim::testing::unitCube;

// Values that need all 17 significant digits (or are extreme) to round-trip.
TriMesh awkwardMesh() {
  TriMesh m = unitCube();
  const double odd[] = {0.1, 1.0 / 3.0, M_PI, -2.5e17, 1e-300, 4.9406564584124654e-324, 123456.78901234567, -0.0};
  for (std::size_t i = 0; i < m.vertices.size(); ++i) m.vertices[i] += Vec3(odd[i], odd[(i + 3) % 8], odd[(i + 5) % 8]);
  return m;
}

void expectSameMesh(const TriMesh& a, const TriMesh& b) {
  ASSERT_EQ(a.numVertices(), b.numVertices());
  ASSERT_EQ(a.numFaces(), b.numFaces());
  for (std::size_t i = 0; i < a.numVertices(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.vertices[i][k], b.vertices[i][k]) << "vertex " << i;
  for (std::size_t f = 0; f < a.numFaces(); ++f) EXPECT_EQ(a.faces[f], b.faces[f]) << "face " << f;
}

// Same triangles as coordinates (for STL, whose reader renumbers vertices).
void expectSameGeometry(const TriMesh& a, const TriMesh& b) {
  ASSERT_EQ(a.numFaces(), b.numFaces());
  for (std::size_t f = 0; f < a.numFaces(); ++f)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(a.vertices[a.faces[f][k]][c], b.vertices[b.faces[f][k]][c]);
}


void putF32(std::string& s, float v) {
  char b[4];
  std::memcpy(b, &v, 4);
  s.append(b, 4);
}

}  // namespace

TEST(IoSurface, ExactRoundTripEveryTextFormat) {
  const std::string dir = tmpDir();
  const TriMesh m = awkwardMesh();
  for (const char* ext : {"obj", "off", "ply"}) {
    for (bool binary : {false, true}) {
      const std::string path = dir + "/round." + ext;
      SurfaceWriteOptions o;
      o.unit = "mm";
      o.binary = binary;
      writeSurface(path, m, o);
      const SurfaceFile back = readSurfaceFile(path);
      SCOPED_TRACE(std::string(ext) + (binary ? " binary" : " ascii"));
      expectSameMesh(m, back.mesh);
      EXPECT_EQ(back.unit, "mm");
    }
  }
  // ASCII STL stores each triangle's coordinates; they round-trip exactly too.
  SurfaceWriteOptions o;
  o.unit = "m";
  writeSurface(dir + "/round.stl", m, o);
  const SurfaceFile stl = readSurfaceFile(dir + "/round.stl");
  expectSameGeometry(m, stl.mesh);
  EXPECT_EQ(stl.mesh.numVertices(), 8u);  // shared corners merged again
  EXPECT_EQ(stl.unit, "m");
  fs::remove_all(dir);
}

TEST(IoSurface, UnitCubeVolumeAndAreaSurviveEveryFormat) {
  const TriMesh cube = unitCube();
  for (SurfaceFormat f : {SurfaceFormat::Obj, SurfaceFormat::Off, SurfaceFormat::PlyAscii, SurfaceFormat::PlyBinary,
                          SurfaceFormat::StlAscii, SurfaceFormat::StlBinary}) {
    const std::string bytes = formatSurface(cube, f, "mm");
    const char* ext = f == SurfaceFormat::Obj ? "x.obj" : f == SurfaceFormat::Off ? "x.off"
                      : (f == SurfaceFormat::PlyAscii || f == SurfaceFormat::PlyBinary) ? "x.ply" : "x.stl";
    const SurfaceFile s = parseSurface(bytes, ext);
    EXPECT_DOUBLE_EQ(enclosedVolume(s.mesh), 1.0) << ext;
    EXPECT_DOUBLE_EQ(surfaceArea(s.mesh), 6.0) << ext;
    const SurfaceTopology t = surfaceTopology(s.mesh);
    EXPECT_TRUE(t.watertight() && t.consistentlyOriented()) << ext;
    EXPECT_EQ(s.unit, "mm") << ext;
  }
}

TEST(IoSurface, HandBuiltBinaryStlTetrahedron) {
  // Tetrahedron (0,0,0) (1,0,0) (0,1,0) (0,0,1), outward faces; volume 1/6.
  const float P[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int F[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  std::string s = "binary STL, units: mm";
  s.resize(80, ' ');
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& f : F) {
    for (int k = 0; k < 3; ++k) putF32(s, 0.0f);  // normal (ignored)
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) putF32(s, P[f[v]][k]);
    s.append(2, '\0');
  }
  ASSERT_EQ(s.size(), 84u + 4 * 50);
  const SurfaceFile r = parseStl(s, "tet.stl");
  EXPECT_EQ(r.mesh.numVertices(), 4u);
  EXPECT_EQ(r.mesh.numFaces(), 4u);
  EXPECT_EQ(r.unit, "mm");
  EXPECT_DOUBLE_EQ(enclosedVolume(r.mesh), 1.0 / 6.0);
  EXPECT_TRUE(surfaceTopology(r.mesh).watertight());

  // Truncated by one byte, and a NaN coordinate.
  EXPECT_NE(errorOf([&] { parseStl(s.substr(0, s.size() - 1), "tet.stl"); }).find("tet.stl: byte 80: binary STL header declares 4"),
            std::string::npos);
  std::string bad = s;
  const float nan = std::nanf("");
  std::memcpy(&bad[84 + 50 + 12 + 4], &nan, 4);
  const std::string e = errorOf([&] { parseStl(bad, "tet.stl"); });
  EXPECT_NE(e.find("byte 146: triangle 1 vertex 0 has a non-finite coordinate"), std::string::npos) << e;
}

TEST(IoSurface, ObjFaceFormsNegativeIndicesAndFans) {
  const std::string obj =
      "# a unit square as one quad, then the same as a relative-index quad\n"
      "# units: mm\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
      "g square\ns off\nusemtl none\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "f -4//1 -3//1 -2//1 -1//1\n"
      "f 1/1 2/2 3/3\n";
  const SurfaceFile s = parseObj(obj, "square.obj");
  EXPECT_EQ(s.unit, "mm");
  ASSERT_EQ(s.mesh.numFaces(), 5u);
  EXPECT_EQ(s.mesh.faces[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(s.mesh.faces[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(s.mesh.faces[2], s.mesh.faces[0]);
  EXPECT_EQ(s.mesh.faces[3], s.mesh.faces[1]);
  EXPECT_DOUBLE_EQ(surfaceArea(s.mesh), 2.5);
}

TEST(IoSurface, ObjErrorsNameTheLine) {
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  auto err = [&](const std::string& body) { return errorOf([&] { parseObj(head + body, "bad.obj"); }); };
  EXPECT_NE(err("v 1 2 nan\n").find("bad.obj:4: expected vertex z as a finite number, found 'nan'"), std::string::npos);
  EXPECT_NE(err("v 1 2\n").find("bad.obj:4: line ends early: expected vertex z"), std::string::npos);
  EXPECT_NE(err("v 1 2 3e999\n").find("bad.obj:4:"), std::string::npos);
  EXPECT_NE(err("v 1 2 3x\n").find("found '3x'"), std::string::npos);
  EXPECT_NE(err("f 1 2 9\n").find("bad.obj:4: face corner 3: vertex index 9 out of range (3 vertex(s)"), std::string::npos);
  EXPECT_NE(err("f 1 0 2\n").find("bad.obj:4: face corner 2: vertex index 0"), std::string::npos);
  EXPECT_NE(err("f 1 2 -4\n").find("bad.obj:4:"), std::string::npos);
  EXPECT_NE(err("f 1 2\n").find("bad.obj:4: face has 2 vertices, expected at least 3"), std::string::npos);
  EXPECT_NE(err("f 1/1 2/1 3/1\n").find("texture coordinate index 1 out of range"), std::string::npos);
  EXPECT_NE(err("f 1 2//1 3\n").find("mixes"), std::string::npos);
  EXPECT_NE(err("l 1 2\n").find("bad.obj:4: unsupported OBJ statement 'l'"), std::string::npos);
}

TEST(IoSurface, OffWithCommentsQuadAndColour) {
  const std::string off =
      "OFF\n# units: m\n# a square pyramid (base 2x2, height 3): volume 4\n5 5 0\n"
      "-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n0 0 3  # apex\n"
      "4 0 3 2 1\n3 0 1 4 255 0 0\n3 1 2 4\n3 2 3 4\n3 3 0 4\n";
  const SurfaceFile s = parseOff(off, "pyr.off");
  EXPECT_EQ(s.unit, "m");
  EXPECT_EQ(s.mesh.numFaces(), 6u);
  EXPECT_NEAR(enclosedVolume(s.mesh), 4.0, 1e-14);
  EXPECT_TRUE(surfaceTopology(s.mesh).watertight());

  EXPECT_NE(errorOf([&] { parseOff(off.substr(0, off.find("3 3 0 4")), "pyr.off"); }).find("pyr.off:13: file ends after 4 of 5 faces"),
            std::string::npos);
  std::string bad = off;
  bad.replace(bad.find("3 1 2 4"), 7, "3 1 2 5");
  EXPECT_NE(errorOf([&] { parseOff(bad, "pyr.off"); }).find("pyr.off:12: vertex index of face 2 is 5, expected 0..4"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { parseOff("COFF\n", "c.off"); }).find("c.off:1: expected the keyword OFF"), std::string::npos);
}

TEST(IoSurface, PlyAsciiExtraPropertiesAndBigEndianBinary) {
  const std::string ascii =
      "ply\nformat ascii 1.0\ncomment units: mm\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
      "property int flags\nend_header\n0 0 0 1\n2 0 0 2\n2 2 0 3\n0 2 0 4\n4 0 1 2 3 7\n";
  const SurfaceFile a = parsePly(ascii, "sq.ply");
  EXPECT_EQ(a.unit, "mm");
  EXPECT_EQ(a.mesh.numFaces(), 2u);
  EXPECT_DOUBLE_EQ(surfaceArea(a.mesh), 4.0);

  // The same as binary_big_endian, byte by byte.
  std::string b =
      "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto putBE = [&b](const void* p, int n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (int i = n - 1; i >= 0; --i) b.push_back(static_cast<char>(c[i]));
  };
  const double xyz[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  for (const auto& p : xyz)
    for (double v : p) putBE(&v, 8);
  b.push_back(4);
  for (std::int32_t i = 0; i < 4; ++i) putBE(&i, 4);
  const SurfaceFile be = parsePly(b, "sq_be.ply");
  expectSameMesh(a.mesh, be.mesh);

  const std::string e = errorOf([&] { parsePly(b.substr(0, b.size() - 2), "sq_be.ply"); });
  EXPECT_NE(e.find("sq_be.ply: byte"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  std::string badIdx = ascii;
  badIdx.replace(badIdx.find("4 0 1 2 3 7"), 11, "4 0 1 2 4 7");
  EXPECT_NE(errorOf([&] { parsePly(badIdx, "sq.ply"); }).find("sq.ply:17: face 0 uses vertex 4, expected 0..3"), std::string::npos);
  EXPECT_NE(errorOf([&] { parsePly("ply\nformat ascii 1.0\nelement vertex 1\n", "h.ply"); }).find("expected 'end_header'"),
            std::string::npos);
}

TEST(IoSurface, AtomicWriteRejectsInvalidMeshAndUnknownExtension) {
  const std::string dir = tmpDir();
  TriMesh m = unitCube();
  m.faces[3][1] = 8;
  EXPECT_THROW(writeSurface(dir + "/bad.obj", m), InputError);
  EXPECT_FALSE(fs::exists(dir + "/bad.obj"));
  EXPECT_NE(errorOf([&] { writeSurface(dir + "/x.xyz", unitCube()); }).find("unknown surface file extension 'xyz'"), std::string::npos);
  EXPECT_NE(errorOf([&] { readSurface(dir + "/missing.obj"); }).find("missing.obj"), std::string::npos);
  fs::remove_all(dir);
}

TEST(IoSurface, ArtiSynthReferenceSurfaces) {
  const fs::path dir = fs::path(OROSIM_SOURCE_DIR) / ".." / "shared" / "reference" / "artisynth";
  if (!fs::exists(dir / "tongueSurface.obj"))
    GTEST_SKIP() << "reference surfaces not found in " << dir << " (they are not part of the repository)";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".obj") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    const SurfaceFile s = readSurfaceFile(entry.path().string());
    EXPECT_GT(s.mesh.numVertices(), 0u);
    EXPECT_GT(s.mesh.numFaces(), 0u);
    EXPECT_EQ(s.unit, "");  // none of them declares a unit
    const auto box = boundingBox(s.mesh.vertices);
    const double extent = box.diagonal().maxCoeff();
    if (name == "airway.obj") {
      EXPECT_GT(extent, 20.0);  // millimetres
    } else {
      EXPECT_LT(extent, 0.5);  // metres: a head is well under half a metre
      EXPECT_GT(extent, 0.01);
    }
    const SurfaceTopology t = surfaceTopology(s.mesh);
    if (name == "tongueSurface.obj" || name == "ubcjaw_symmetric.obj") {
      EXPECT_TRUE(t.watertight());
    }
    if (name == "ubchyoid_symmetric.obj") {
      EXPECT_EQ(t.boundaryEdges, 6);
    }
  }
  EXPECT_GE(files, 4);
}
