// NIfTI-1: hand-built headers (little and big endian), every read datatype, scaling, the
// three affine methods, units, vector images, exact write/read round trips (.nii, .nii.gz,
// int16), and each documented error.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "src/core/error.h"
#include "tests/core/test_util.h"
#include "src/core/nifti.h"
#include "src/core/text_input.h"

namespace fs = std::filesystem;
using namespace orosim;
using namespace orosim::core;
using orosim::testing::errorOf;

namespace {


// A byte-level NIfTI-1 header writer independent of the library's writer.
struct HandHeader {
  bool big = false;
  std::string b = std::string(352, '\0');
  template <class T>
  void put(int off, T v) {
    unsigned char c[sizeof(T)];
    std::memcpy(c, &v, sizeof(T));
    if (big)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(c[i], c[sizeof(T) - 1 - i]);
    std::memcpy(&b[off], c, sizeof(T));
  }
  template <class T>
  void data(T v) {
    unsigned char c[sizeof(T)];
    std::memcpy(c, &v, sizeof(T));
    if (big)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(c[i], c[sizeof(T) - 1 - i]);
    b.append(reinterpret_cast<char*>(c), sizeof(T));
  }
  HandHeader(bool bigEndian, std::array<int, 3> dims, int ncomp, int datatype, int bitpix) : big(bigEndian) {
    put<std::int32_t>(0, 348);
    const std::int16_t dim[8] = {static_cast<std::int16_t>(ncomp > 1 ? 5 : 3), static_cast<std::int16_t>(dims[0]),
                                 static_cast<std::int16_t>(dims[1]), static_cast<std::int16_t>(dims[2]), 1,
                                 static_cast<std::int16_t>(ncomp), 1, 1};
    for (int i = 0; i < 8; ++i) put<std::int16_t>(40 + 2 * i, dim[i]);
    if (ncomp > 1) put<std::int16_t>(68, 1007);
    put<std::int16_t>(70, static_cast<std::int16_t>(datatype));
    put<std::int16_t>(72, static_cast<std::int16_t>(bitpix));
    put<float>(76, 1.0f);
    for (int i = 1; i <= 3; ++i) put<float>(76 + 4 * i, 1.0f);
    put<float>(108, 352.0f);
    b[123] = 2;  // mm
    std::memcpy(&b[344], "n+1\0", 4);
  }
};

}  // namespace

TEST(Nifti, HandBuiltInt16WithScalingAndSformBothByteOrders) {
  for (bool big : {false, true}) {
    HandHeader h(big, {2, 3, 4}, 1, 4, 16);
    h.put<float>(80, 0.5f), h.put<float>(84, 0.5f), h.put<float>(88, 2.0f);
    h.put<float>(112, 2.0f);   // scl_slope
    h.put<float>(116, -1.0f);  // scl_inter
    h.put<std::int16_t>(254, 1);  // sform_code
    const float srow[3][4] = {{0.5f, 0, 0, -10}, {0, 0.5f, 0, 20}, {0, 0, 2, 30.25f}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.put<float>(280 + 16 * r + 4 * c, srow[r][c]);
    for (int v = 0; v < 24; ++v) h.data<std::int16_t>(static_cast<std::int16_t>(v - 5));
    const Image img = parseNifti(h.b, big ? "be.nii" : "le.nii");
    SCOPED_TRACE(big ? "big endian" : "little endian");
    EXPECT_EQ(img.dims, (std::array<int, 3>{2, 3, 4}));
    EXPECT_EQ(img.ncomp, 1);
    EXPECT_EQ(img.unit, "mm");
    EXPECT_EQ(img.at(0, 0, 0), 2.0f * -5 - 1);
    EXPECT_EQ(img.at(1, 2, 3), 2.0f * 18 - 1);  // voxel 1 + 2*2 + 3*6 = 23
    EXPECT_EQ(img.spacing, Eigen::Vector3d(0.5, 0.5, 2));
    EXPECT_EQ(img.worldOf(1, 2, 3), Eigen::Vector3d(-9.5, 21, 36.25));
    validateImage(img, "img");
  }
}

TEST(Nifti, EveryReadDatatype) {
  const int types[][2] = {{2, 8}, {256, 8}, {4, 16}, {512, 16}, {8, 32}, {768, 32}, {16, 32}, {64, 64}};
  for (const auto& t : types) {
    HandHeader h(false, {3, 1, 1}, 1, t[0], t[1]);
    const bool isSigned = t[0] == 256 || t[0] == 4 || t[0] == 8 || t[0] == 16 || t[0] == 64;
    const double vals[3] = {0, 7, isSigned ? -3.0 : 200.0};
    for (double v : vals) {
      switch (t[0]) {
        case 2: h.data<std::uint8_t>(static_cast<std::uint8_t>(v)); break;
        case 256: h.data<std::int8_t>(static_cast<std::int8_t>(v)); break;
        case 4: h.data<std::int16_t>(static_cast<std::int16_t>(v)); break;
        case 512: h.data<std::uint16_t>(static_cast<std::uint16_t>(v)); break;
        case 8: h.data<std::int32_t>(static_cast<std::int32_t>(v)); break;
        case 768: h.data<std::uint32_t>(static_cast<std::uint32_t>(v)); break;
        case 16: h.data<float>(static_cast<float>(v)); break;
        case 64: h.data<double>(v); break;
      }
    }
    const Image img = parseNifti(h.b, "t.nii");
    for (int i = 0; i < 3; ++i) EXPECT_EQ(img.data[i], static_cast<float>(vals[i])) << "datatype " << t[0];
  }
}

TEST(Nifti, QformRotationUnitsAndMethodOne) {
  HandHeader h(false, {2, 2, 2}, 1, 16, 32);
  h.put<std::int16_t>(252, 1);  // qform only: 90 degrees about z, qfac -1
  h.put<float>(76, -1.0f);
  h.put<float>(80, 2.0f), h.put<float>(84, 3.0f), h.put<float>(88, 4.0f);
  h.put<float>(264, static_cast<float>(std::sqrt(0.5)));  // quatern_d
  h.put<float>(268, 1.0f), h.put<float>(272, 2.0f), h.put<float>(276, 3.0f);
  h.b[123] = 1;  // metres
  for (int v = 0; v < 8; ++v) h.data<float>(static_cast<float>(v));
  const Image img = parseNifti(h.b, "q.nii");
  EXPECT_EQ(img.unit, "m");
  // x' = R (2i, 3j, -4k) + offset, R: x->y, y->-x; then metres -> mm.
  const Eigen::Vector3d w = img.worldOf(1, 1, 1);
  EXPECT_NEAR(w.x(), 1000 * (1 - 3), 1e-3);
  EXPECT_NEAR(w.y(), 1000 * (2 + 2), 1e-3);
  EXPECT_NEAR(w.z(), 1000 * (3 - 4), 1e-3);
  EXPECT_NEAR(img.spacing.x(), 2000, 1e-3);

  HandHeader m(false, {2, 2, 2}, 1, 16, 32);  // neither qform nor sform: diag(pixdim), microns
  m.put<float>(80, 500.0f);
  m.b[123] = 3;
  for (int v = 0; v < 8; ++v) m.data<float>(0);
  const Image u = parseNifti(m.b, "u.nii");
  EXPECT_EQ(u.unit, "um");
  EXPECT_DOUBLE_EQ(u.spacing.x(), 0.5);
  EXPECT_DOUBLE_EQ(u.affine(1, 1), 1e-3);
}

TEST(Nifti, VectorImageLayout) {
  HandHeader h(false, {2, 1, 1}, 3, 16, 32);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 2; ++i) h.data<float>(static_cast<float>(10 * c + i));
  const Image img = parseNifti(h.b, "v.nii");
  EXPECT_EQ(img.ncomp, 3);
  EXPECT_EQ(img.intentCode, 1007);
  EXPECT_EQ(img.at(1, 0, 0, 2), 21.0f);
  EXPECT_EQ(img.at(0, 0, 0, 1), 10.0f);
}

TEST(Nifti, WriteReadRoundTripIsExact) {
  const fs::path dir = fs::temp_directory_path() / ("orosim_nifti_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Image img;
  img.dims = {4, 3, 2};
  img.ncomp = 3;
  img.affine << 0, -0.75, 0, 12.5, 1.5, 0, 0, -3.25, 0, 0, 2, 100, 0, 0, 0, 1;  // rotation + scaling, float-exact
  img.description = "round trip";
  img.data.resize(img.numVoxels() * 3);
  for (std::size_t v = 0; v < img.data.size(); ++v) img.data[v] = static_cast<float>(std::sin(0.37 * v) * 1e3);
  for (const char* name : {"a.nii", "a.nii.gz"}) {
    const std::string path = (dir / name).string();
    writeNifti(path, img);
    const Image r = readNifti(path);
    SCOPED_TRACE(name);
    EXPECT_EQ(r.dims, img.dims);
    EXPECT_EQ(r.ncomp, 3);
    EXPECT_EQ(r.data, img.data);
    EXPECT_EQ(r.affine, img.affine);
    EXPECT_EQ(r.spacing, Eigen::Vector3d(1.5, 0.75, 2));
    EXPECT_EQ(r.description, "round trip");
  }
  // The qform written beside the sform describes the same transform.
  std::string bytes = formatNifti(img);
  bytes[254] = 0;  // sform_code = 0 -> the reader falls back to the qform
  const Image q = parseNifti(bytes, "q.nii");
  EXPECT_LT((q.affine - img.affine).cwiseAbs().maxCoeff(), 1e-5);

  Image s;
  s.dims = {3, 1, 1};
  s.data = {-32768, 0, 32767};
  writeNifti((dir / "i.nii").string(), s, NiftiDatatype::Int16);
  EXPECT_EQ(readNifti((dir / "i.nii").string()).data, s.data);
  s.data[1] = 0.5f;
  EXPECT_NE(errorOf([&] { formatNifti(s, NiftiDatatype::Int16); }).find("0.5 (index 1) is not an integer in [-32768, 32767]"),
            std::string::npos);
  // Int16 with a step: values come back within step / 2 (scl_slope), the stored integers
  // are round(value / step), and out-of-range values are refused, not clamped.
  Image f;
  f.dims = {4, 1, 1};
  f.ncomp = 3;
  for (int v = 0; v < 12; ++v) f.data.push_back(static_cast<float>(-7.3 + 1.2345678 * v));
  writeNifti((dir / "f.nii.gz").string(), f, NiftiDatatype::Int16, 0.01);
  const Image fr = readNifti((dir / "f.nii.gz").string());
  ASSERT_EQ(fr.data.size(), f.data.size());
  EXPECT_EQ(fr.ncomp, 3);
  double worst = 0;
  for (std::size_t v = 0; v < f.data.size(); ++v) worst = std::max(worst, std::abs(double(fr.data[v]) - f.data[v]));
  EXPECT_LE(worst, 0.005 + 1e-5);
  EXPECT_GT(worst, 1e-4);  // it really was quantised
  const std::string fb = formatNifti(f, NiftiDatatype::Int16, 0.01);
  std::int16_t first;
  std::memcpy(&first, fb.data() + 352, 2);
  EXPECT_EQ(first, -730);
  f.data[5] = 400.0f;  // 40000 steps
  EXPECT_NE(errorOf([&] { formatNifti(f, NiftiDatatype::Int16, 0.01); }).find("(index 5) / step 0.01 is outside [-32768, 32767]"),
            std::string::npos);
  EXPECT_THROW(formatNifti(f, NiftiDatatype::Int16, 0.0), InputError);
  // Truncated gzip file.
  const std::string gz = readFileBytes((dir / "a.nii.gz").string());
  {
    std::ofstream o(dir / "t.nii.gz", std::ios::binary);
    o.write(gz.data(), static_cast<std::streamsize>(gz.size() / 2));
  }
  EXPECT_THROW(readNifti((dir / "t.nii.gz").string()), InputError);
  EXPECT_THROW(parseNifti(gz.substr(0, gz.size() / 2), "t.nii.gz"), InputError);
  fs::remove_all(dir);
}

TEST(Nifti, ErrorsNameTheField) {
  HandHeader h(false, {2, 2, 2}, 1, 16, 32);
  for (int v = 0; v < 8; ++v) h.data<float>(1.0f);
  EXPECT_NO_THROW(parseNifti(h.b, "ok.nii"));
  EXPECT_NE(errorOf([&] { parseNifti(h.b.substr(0, h.b.size() - 1), "t.nii"); }).find("t.nii: data: truncated: 8 voxels of 4 bytes need bytes 352..384, the file has 383"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { parseNifti(h.b.substr(0, 100), "s.nii"); }).find("s.nii: header: file has 100 bytes"), std::string::npos);
  std::string bad = h.b;
  bad[0] = 0x5d;
  EXPECT_NE(errorOf([&] { parseNifti(bad, "b.nii"); }).find("b.nii: sizeof_hdr (byte 0): is 349, expected 348"), std::string::npos);
  bad = h.b;
  bad[345] = 'x';
  EXPECT_NE(errorOf([&] { parseNifti(bad, "m.nii"); }).find("m.nii: magic (byte 344)"), std::string::npos);
  bad = h.b;
  std::memcpy(&bad[344], "ni1\0", 4);
  EXPECT_NE(errorOf([&] { parseNifti(bad, "p.nii"); }).find("two-file"), std::string::npos);
  HandHeader d(false, {2, 2, 2}, 1, 128, 24);  // RGB24: unsupported
  EXPECT_NE(errorOf([&] { parseNifti(d.b, "d.nii"); }).find("d.nii: datatype (byte 70): unsupported code 128"), std::string::npos);
  HandHeader bp(false, {2, 2, 2}, 1, 16, 16);
  EXPECT_NE(errorOf([&] { parseNifti(bp.b, "bp.nii"); }).find("bitpix (byte 72): is 16, datatype 16 needs 32"), std::string::npos);

  Image img = parseNifti(h.b, "ok.nii");
  img.at(1, 0, 1) = NAN;
  img.at(0, 1, 1) = NAN;
  EXPECT_NE(errorOf([&] { validateImage(img, "scan.nii"); }).find("scan.nii: 2 voxel value(s) are NaN or infinite, the first at voxel (1, 0, 1) component 0"),
            std::string::npos);
  EXPECT_THROW(formatNifti(img), InputError);
}
