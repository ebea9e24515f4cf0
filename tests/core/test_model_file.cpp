// The model file: strict reading with errors naming the JSON path, cross-references,
// round trip, and loading with units.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/json_text.h"
#include "src/core/model_file.h"
#include "src/core/model_loader.h"

using namespace orosim;
using namespace orosim::core;

namespace {

const char* kMinimal = R"({
  "format": "orosim-model", "version": 1,
  "units": {"length": "m", "mass": "kg", "time": "s"},
  "name": "tiny",
  "bodies": [
    {"name": "jaw", "mass": 0.2, "com": [0, 0, 0], "inertia": [1e-4, 2e-4, 3e-4, 0, 0, 0],
     "markers": [{"name": "incisor", "position": [0.01, 0, 0]}]}
  ],
  "muscles": [
    {"name": "M_L", "origin": {"point": [0, 0, 0.05]}, "insertion": {"body": "jaw", "point": [0, 0, 0]},
     "max_force": 100, "opt_length": 0.05, "max_length": 0.06}
  ],
  "exciters": [{"name": "M", "targets": ["M_L"]}]
})";

std::string expectError(const std::string& text) {
  try {
    parseModelJson(text, "model.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string replaced(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  EXPECT_NE(p, std::string::npos) << a;
  return s.replace(p, a.size(), b);
}

}  // namespace

TEST(ModelFile, MinimalModelParses) {
  const ModelSpec m = parseModelJson(kMinimal, "model.json");
  EXPECT_EQ(m.name, "tiny");
  ASSERT_EQ(m.bodies.size(), 1u);
  EXPECT_DOUBLE_EQ(m.bodies[0].inertia(1, 1), 2e-4);
  EXPECT_EQ(m.muscles[0].origin.body, "ground");
  EXPECT_EQ(m.muscles[0].type, "peck");
  EXPECT_DOUBLE_EQ(m.muscles[0].passiveFraction, 0.015);
}

TEST(ModelFile, RoundTripIsExact) {
  ModelSpec m = parseModelJson(kMinimal, "model.json");
  m.bodies[0].com = Vec3(0.1 / 3, -1e-17, 2.0 / 7);
  const std::string j = modelToJson(m);
  const ModelSpec back = parseModelJson(j, "again");
  EXPECT_EQ(back.bodies[0].com, m.bodies[0].com);  // bit-exact through the text
  EXPECT_EQ(modelToJson(back), j);
}

TEST(ModelFile, ErrorsNameThePathAndTheExpectation) {
  EXPECT_NE(expectError(replaced(kMinimal, "\"max_force\": 100", "\"max_force\": -1")).find("/muscles/0/max_force: expected a positive number"),
            std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"mass\": 0.2", "\"mas\": 0.2")).find("/bodies/0"), std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"name\": \"tiny\",", "\"name\": \"tiny\", \"colour\": 1,")).find("/colour: unknown key"),
            std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"length\": \"m\"", "\"length\": \"mm\"")).find("SI"), std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "[\"M_L\"]", "[\"M_X\"]")).find("target 'M_X' is not a bundle or a muscle"),
            std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"body\": \"jaw\"", "\"body\": \"skull\"")).find("body 'skull'"), std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "[1e-4, 2e-4, 3e-4, 0, 0, 0]", "[1e-4, 2e-4, -3e-4, 0, 0, 0]")).find("positive-definite"),
            std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"max_length\": 0.06", "\"max_length\": 0.04")).find("max_length > opt_length"),
            std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"com\": [0, 0, 0]", "\"com\": [0, 0]")).find("/bodies/0/com"), std::string::npos);
  // Broken JSON: the line is named.
  const std::string broken = std::string(kMinimal).substr(0, 200);
  EXPECT_NE(expectError(broken).find("model.json:"), std::string::npos);
  EXPECT_NE(expectError(replaced(kMinimal, "\"version\": 1", "\"version\": 2")).find("version 1"), std::string::npos);
}

TEST(ModelFile, MalformedJsonNamesTheLineAndOverflowIsAnInputError) {
  // The third line holds the error: the message names it.
  EXPECT_NE(expectError("{\n  \"format\": \"orosim-model\",\n  \"version\": ]\n}").find("model.json:3:"), std::string::npos);
  // A number beyond double's range is the parser's out_of_range, not a parse_error: it must
  // still come out as an InputError naming the file (found by fuzz_model).
  const std::string huge = expectError(replaced(kMinimal, "\"mass\": 0.2", "\"mass\": 1e999"));
  EXPECT_NE(huge.find("model.json: not valid JSON"), std::string::npos) << huge;
  EXPECT_NE(huge.find("overflow"), std::string::npos) << huge;
  EXPECT_EQ(lineOfByte("a\nb\nc", 0), 1);
  EXPECT_EQ(lineOfByte("a\nb\nc", 2), 2);
  EXPECT_EQ(lineOfByte("a\nb\nc", 99), 3);
}

TEST(ModelFile, DuplicateNamesAreRejected) {
  const std::string twice = replaced(kMinimal, "\"exciters\": [{\"name\": \"M\", \"targets\": [\"M_L\"]}]",
                                     "\"exciters\": [{\"name\": \"M\", \"targets\": [\"M_L\"]}, {\"name\": \"M\", \"targets\": [\"M_L\"]}]");
  EXPECT_NE(expectError(twice).find("used twice"), std::string::npos);
}

TEST(ModelLoader, UnitsAreAppliedAndMixedUnitsRejected) {
  const auto dir = std::filesystem::temp_directory_path() / "orosim_loader_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TriMesh tri;
  tri.vertices = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 10, 0), Vec3(0, 0, 10)};
  tri.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  SurfaceWriteOptions o;
  o.unit = "mm";
  writeSurface((dir / "jaw.obj").string(), tri, o);
  const std::string withSurface =
      replaced(kMinimal, "\"markers\"", "\"surface\": {\"file\": \"jaw.obj\", \"unit\": \"mm\"}, \"markers\"");
  std::ofstream((dir / "model.json").string()) << withSurface;
  const LoadedModel L = loadModel((dir / "model.json").string());
  EXPECT_NEAR(L.bodySurfaces.at("jaw").vertices[1][0], 0.01, 1e-15);
  // The model file says cm but the OBJ declares mm: mixed units are an input error.
  std::ofstream((dir / "model.json").string()) << replaced(withSurface, "\"unit\": \"mm\"", "\"unit\": \"cm\"");
  try {
    loadModel((dir / "model.json").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mixed units"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
