#include "src/core/nifti.h"

#include <zlib.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "src/core/atomic_file.h"
#include "src/core/error.h"
#include "src/core/text_input.h"

namespace orosim::core {

namespace {

constexpr int kHeaderSize = 348;
constexpr int kVoxOffset = 352;

std::string inflateAll(const std::string& in, const std::string& name) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw IoError(name + ": zlib inflateInit failed");
  std::string out;
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(std::min<std::size_t>(in.size(), std::numeric_limits<uInt>::max()));
  std::size_t consumedBefore = 0;
  char buf[65536];
  int rc = Z_OK;
  for (;;) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof buf;
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(buf, sizeof buf - zs.avail_out);
    if (out.size() > (std::size_t(1) << 34)) {
      inflateEnd(&zs);
      throw InputError(name, 0, "decompressed size exceeds 16 GiB");
    }
    if (rc == Z_STREAM_END) {
      const std::size_t used = consumedBefore + (in.size() - consumedBefore - zs.avail_in);
      if (used + 2 <= in.size() && static_cast<unsigned char>(in[used]) == 0x1f && static_cast<unsigned char>(in[used + 1]) == 0x8b) {
        consumedBefore = used;
        inflateReset(&zs);
        zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + used));
        zs.avail_in = static_cast<uInt>(std::min<std::size_t>(in.size() - used, std::numeric_limits<uInt>::max()));
        continue;
      }
      break;
    }
    if (rc == Z_BUF_ERROR && zs.avail_in == 0) break;  // input exhausted before the end of the stream
    if (rc != Z_OK) {
      const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
      inflateEnd(&zs);
      throw InputError(name, 0, "corrupt gzip data: " + msg);
    }
  }
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) throw InputError(name, 0, "gzip stream is truncated (decompressed " + std::to_string(out.size()) + " bytes)");
  return out;
}

class HeaderReader {
 public:
  HeaderReader(const std::string& b, bool swap) : b_(b), swap_(swap) {}
  std::int16_t i16(int off) const { return get<std::int16_t>(off); }
  std::int32_t i32(int off) const { return get<std::int32_t>(off); }
  float f32(int off) const { return get<float>(off); }
  template <class T>
  T get(std::size_t off) const {
    unsigned char c[sizeof(T)];
    std::memcpy(c, b_.data() + off, sizeof(T));
    if (swap_)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(c[i], c[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, c, sizeof(T));
    return v;
  }

 private:
  const std::string& b_;
  bool swap_;
};

std::int32_t bswap32(std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  return static_cast<std::int32_t>((u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24));
}

int datatypeSize(int dt) {
  switch (dt) {
    case 2: case 256: return 1;    // uint8, int8
    case 4: case 512: return 2;    // int16, uint16
    case 8: case 768: case 16: return 4;  // int32, uint32, float32
    case 64: return 8;             // float64
  }
  return 0;
}

}  // namespace

Image parseNifti(const std::string& input, const std::string& name) {
  const bool gz = input.size() >= 2 && static_cast<unsigned char>(input[0]) == 0x1f && static_cast<unsigned char>(input[1]) == 0x8b;
  const std::string inflated = gz ? inflateAll(input, name) : std::string();
  const std::string& b = gz ? inflated : input;
  auto fail = [&](const std::string& field, const std::string& msg) -> InputError {
    return InputError(name, 0, field + ": " + msg);
  };
  if (b.size() < static_cast<std::size_t>(kHeaderSize))
    throw fail("header", "file has " + std::to_string(b.size()) + " bytes, a NIfTI-1 header needs 348 (truncated)");
  std::int32_t sz;
  std::memcpy(&sz, b.data(), 4);
  bool swap = false;
  if (sz != kHeaderSize) {
    if (bswap32(sz) == kHeaderSize) swap = true;
    else if (sz == 540 || bswap32(sz) == 540) throw fail("sizeof_hdr (byte 0)", "540 is a NIfTI-2 header, only NIfTI-1 is supported");
    else throw fail("sizeof_hdr (byte 0)", "is " + std::to_string(sz) + ", expected 348");
  }
  const HeaderReader h(b, swap);
  const std::string magic(b.data() + 344, 4);
  if (magic == std::string("ni1\0", 4))
    throw fail("magic (byte 344)", "'ni1' is a two-file .hdr/.img pair; expected a single-file 'n+1' image");
  if (magic != std::string("n+1\0", 4)) throw fail("magic (byte 344)", "expected \"n+1\", found bytes that are not a NIfTI-1 magic");

  Image img;
  int dim[8];
  for (int i = 0; i < 8; ++i) dim[i] = h.i16(40 + 2 * i);
  if (dim[0] < 1 || dim[0] > 7) throw fail("dim[0] (byte 40)", "is " + std::to_string(dim[0]) + ", expected 1..7");
  for (int i = 1; i <= dim[0]; ++i)
    if (dim[i] < 1) throw fail("dim[" + std::to_string(i) + "]", "is " + std::to_string(dim[i]) + ", expected >= 1");
  auto d = [&](int i) { return i <= dim[0] ? dim[i] : 1; };
  if (d(4) != 1) throw fail("dim[4]", "is " + std::to_string(d(4)) + ": 4D time series are not supported (expected 1)");
  if (d(6) != 1 || d(7) != 1) throw fail("dim[6..7]", "must be 1 (6D/7D images are not supported)");
  img.dims = {d(1), d(2), d(3)};
  img.ncomp = d(5);
  img.intentCode = h.i16(68);

  const int datatype = h.i16(70), bitpix = h.i16(72);
  const int bytesPer = datatypeSize(datatype);
  if (bytesPer == 0)
    throw fail("datatype (byte 70)", "unsupported code " + std::to_string(datatype) +
                                         " (expected 2 uint8, 4 int16, 8 int32, 16 float32, 64 float64, 256 int8, 512 uint16, 768 uint32)");
  if (bitpix != 8 * bytesPer)
    throw fail("bitpix (byte 72)", "is " + std::to_string(bitpix) + ", datatype " + std::to_string(datatype) + " needs " +
                                       std::to_string(8 * bytesPer));

  float pixdim[8];
  for (int i = 0; i < 8; ++i) pixdim[i] = h.f32(76 + 4 * i);
  const float voxOffset = h.f32(108);
  float slope = h.f32(112), inter = h.f32(116);
  const int units = static_cast<unsigned char>(b[123]) & 0x07;
  const int qformCode = h.i16(252), sformCode = h.i16(254);
  {
    const char* desc = b.data() + 148;
    img.description.assign(desc, strnlen(desc, 80));
  }

  double toMm = 1;
  switch (units) {
    case 0: img.unit = ""; break;
    case 1: img.unit = "m", toMm = 1000; break;
    case 2: img.unit = "mm"; break;
    case 3: img.unit = "um", toMm = 1e-3; break;
    default: throw fail("xyzt_units (byte 123)", "spatial unit code " + std::to_string(units) + " is not 0..3");
  }
  for (int i = 1; i <= 3; ++i) {
    if (!std::isfinite(pixdim[i])) throw fail("pixdim[" + std::to_string(i) + "]", "is not finite");
    if (i <= dim[0] && !(pixdim[i] > 0) && sformCode <= 0)
      throw fail("pixdim[" + std::to_string(i) + "]", "is " + describeNumber(pixdim[i]) + ", expected a positive voxel size");
  }
  auto px = [&](int i) { return (i <= dim[0] && pixdim[i] > 0) ? double(pixdim[i]) : 1.0; };

  Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
  if (sformCode > 0) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        const float v = h.f32(280 + 16 * r + 4 * c);
        if (!std::isfinite(v)) throw fail("srow_" + std::string(1, "xyz"[r]), "is not finite");
        A(r, c) = v;
      }
  } else if (qformCode > 0) {
    const double qb = h.f32(256), qc = h.f32(260), qd = h.f32(264);
    const double ox = h.f32(268), oy = h.f32(272), oz = h.f32(276);
    if (!std::isfinite(qb) || !std::isfinite(qc) || !std::isfinite(qd)) throw fail("quatern_b/c/d", "not finite");
    if (!std::isfinite(ox) || !std::isfinite(oy) || !std::isfinite(oz)) throw fail("qoffset_x/y/z", "not finite");
    double a = 1.0 - (qb * qb + qc * qc + qd * qd), bb = qb, cc = qc, dd = qd;
    if (a < 1e-7) {  // as nifti1_io: renormalise (b, c, d), 180 degree rotation
      const double n = std::sqrt(qb * qb + qc * qc + qd * qd);
      if (!(n > 0)) throw fail("quatern_b/c/d", "degenerate quaternion");
      bb /= n, cc /= n, dd /= n, a = 0;
    } else {
      a = std::sqrt(a);
    }
    Eigen::Matrix3d R;
    R << a * a + bb * bb - cc * cc - dd * dd, 2 * (bb * cc - a * dd), 2 * (bb * dd + a * cc),
        2 * (bb * cc + a * dd), a * a + cc * cc - bb * bb - dd * dd, 2 * (cc * dd - a * bb),
        2 * (bb * dd - a * cc), 2 * (cc * dd + a * bb), a * a + dd * dd - cc * cc - bb * bb;
    const double qfac = pixdim[0] < 0 ? -1.0 : 1.0;
    A.block<3, 1>(0, 0) = R.col(0) * px(1);
    A.block<3, 1>(0, 1) = R.col(1) * px(2);
    A.block<3, 1>(0, 2) = R.col(2) * (qfac * px(3));
    A.block<3, 1>(0, 3) = Eigen::Vector3d(ox, oy, oz);
  } else {
    A(0, 0) = px(1), A(1, 1) = px(2), A(2, 2) = px(3);
  }
  A.topRows<3>() *= toMm;
  const double det = A.topLeftCorner<3, 3>().determinant();
  if (!std::isfinite(det) || det == 0) throw fail(sformCode > 0 ? "srow" : "pixdim", "the voxel-to-world transform is singular");
  img.affine = A;
  for (int c = 0; c < 3; ++c) img.spacing[c] = A.block<3, 1>(0, c).norm();

  if (!std::isfinite(voxOffset) || voxOffset < kHeaderSize || voxOffset != std::floor(voxOffset) || voxOffset > 1e15)
    throw fail("vox_offset (byte 108)", "is " + describeNumber(voxOffset) + ", expected an integer >= 348");
  const std::size_t off = static_cast<std::size_t>(voxOffset);
  unsigned long long nvox = 1;
  for (unsigned long long f : {(unsigned long long)img.dims[0], (unsigned long long)img.dims[1], (unsigned long long)img.dims[2],
                               (unsigned long long)img.ncomp})
    if (__builtin_mul_overflow(nvox, f, &nvox)) throw fail("dim", "image size overflows");
  unsigned long long need;
  if (__builtin_mul_overflow(nvox, static_cast<unsigned long long>(bytesPer), &need) || off > b.size() ||
      need > b.size() - off)
    throw fail("data", "truncated: " + std::to_string(nvox) + " voxels of " + std::to_string(bytesPer) +
                           " bytes need bytes " + std::to_string(off) + ".." + (need > (1ull << 62) ? std::string("(overflow)") : std::to_string(off + need)) +
                           ", the file has " + std::to_string(b.size()));
  const bool scale = slope != 0;
  if (scale && (!std::isfinite(slope) || !std::isfinite(inter)))
    throw fail("scl_slope/scl_inter (byte 112)", "not finite");
  img.data.resize(nvox);
  for (unsigned long long v = 0; v < nvox; ++v) {
    const std::size_t p = off + v * bytesPer;
    double x = 0;
    switch (datatype) {
      case 2: x = static_cast<unsigned char>(b[p]); break;
      case 256: x = static_cast<signed char>(b[p]); break;
      case 4: x = h.get<std::int16_t>(p); break;
      case 512: x = h.get<std::uint16_t>(p); break;
      case 8: x = h.get<std::int32_t>(p); break;
      case 768: x = h.get<std::uint32_t>(p); break;
      case 16: x = h.get<float>(p); break;
      case 64: x = h.get<double>(p); break;
    }
    img.data[v] = static_cast<float>(scale ? x * slope + inter : x);
  }
  return img;
}

Image readNifti(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw InputError(path, 0, "cannot open file for reading");
  std::string bytes;
  char buf[1 << 16];
  for (;;) {
    const int n = gzread(f, buf, sizeof buf);
    if (n < 0) {
      int err;
      const std::string msg = gzerror(f, &err);
      gzclose(f);
      throw InputError(path, 0, "corrupt or truncated gzip data: " + msg);
    }
    if (n == 0) break;
    bytes.append(buf, n);
  }
  int err = Z_OK;
  const std::string msg = gzerror(f, &err);
  gzclose(f);
  if (err != Z_OK && err != Z_STREAM_END) throw InputError(path, 0, "corrupt or truncated gzip data: " + msg);
  return parseNifti(bytes, path);
}

void validateImage(const Image& img, const std::string& what) {
  for (int k = 0; k < 3; ++k)
    if (img.dims[k] < 1) throw InputError(what + ": dimension " + std::to_string(k) + " is " + std::to_string(img.dims[k]));
  if (img.ncomp < 1) throw InputError(what + ": ncomp is " + std::to_string(img.ncomp));
  const std::size_t n = img.numVoxels() * img.ncomp;
  if (img.data.size() != n)
    throw InputError(what + ": holds " + std::to_string(img.data.size()) + " values, expected " + std::to_string(n));
  std::size_t bad = 0, first = 0;
  for (std::size_t v = 0; v < n; ++v)
    if (!std::isfinite(img.data[v]) && bad++ == 0) first = v;
  if (bad) {
    const std::size_t nx = img.dims[0], ny = img.dims[1], nz = img.dims[2];
    throw InputError(what + ": " + std::to_string(bad) + " voxel value(s) are NaN or infinite, the first at voxel (" +
                     std::to_string(first % nx) + ", " + std::to_string(first / nx % ny) + ", " +
                     std::to_string(first / (nx * ny) % nz) + ") component " + std::to_string(first / (nx * ny * nz)));
  }
  if (!img.affine.allFinite()) throw InputError(what + ": affine is not finite");
}

namespace {

void put16(std::string& s, int off, std::int16_t v) { std::memcpy(&s[off], &v, 2); }
void put32(std::string& s, int off, std::int32_t v) { std::memcpy(&s[off], &v, 4); }
void putF(std::string& s, int off, double v) {
  const float f = static_cast<float>(v);
  std::memcpy(&s[off], &f, 4);
}

}  // namespace

std::string formatNifti(const Image& img, NiftiDatatype type, double step) {
  validateImage(img, "image to write");
  const bool quantised = type == NiftiDatatype::Int16 && step != 1.0;
  if (type == NiftiDatatype::Int16 && !(std::isfinite(step) && step > 0))
    throw InputError("image to write: the int16 step (scl_slope) must be a positive number, got " + describeNumber(step));
  for (int k = 0; k < 3; ++k)
    if (img.dims[k] > 32767) throw InputError("image to write: dimension " + std::to_string(k) + " exceeds 32767");
  if (img.ncomp > 32767) throw InputError("image to write: too many components");
  const Eigen::Matrix3d M = img.affine.topLeftCorner<3, 3>();
  if (img.affine.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) throw InputError("image to write: affine's last row must be 0 0 0 1");
  if (!(std::abs(M.determinant()) > 0)) throw InputError("image to write: affine is singular");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(static_cast<float>(img.affine(r, c)))) throw InputError("image to write: affine does not fit float32");

  std::string s(kVoxOffset, '\0');
  put32(s, 0, kHeaderSize);
  s[38] = 'r';  // "regular", as NIfTI-1 writers set it
  const bool vec = img.ncomp > 1;
  const std::int16_t dims[8] = {static_cast<std::int16_t>(vec ? 5 : 3), static_cast<std::int16_t>(img.dims[0]),
                                static_cast<std::int16_t>(img.dims[1]), static_cast<std::int16_t>(img.dims[2]), 1,
                                static_cast<std::int16_t>(img.ncomp), 1, 1};
  for (int i = 0; i < 8; ++i) put16(s, 40 + 2 * i, dims[i]);
  put16(s, 68, vec ? 1007 : static_cast<std::int16_t>(img.intentCode));
  put16(s, 70, type == NiftiDatatype::Float32 ? 16 : 4);
  put16(s, 72, type == NiftiDatatype::Float32 ? 32 : 16);

  // qform: rotation + (possibly flipped) z; only when the affine has orthogonal columns.
  Eigen::Vector3d len(M.col(0).norm(), M.col(1).norm(), M.col(2).norm());
  Eigen::Matrix3d R = M * len.cwiseInverse().asDiagonal();
  double qfac = 1;
  if (R.determinant() < 0) {
    qfac = -1;
    R.col(2) *= -1;
  }
  const bool orthonormal = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6;
  putF(s, 76, qfac);
  for (int i = 0; i < 3; ++i) putF(s, 80 + 4 * i, len[i]);
  putF(s, 108, kVoxOffset);
  putF(s, 112, quantised ? step : 1.0);
  putF(s, 116, 0.0);
  s[123] = 2 | 8;  // mm, seconds
  std::strncpy(&s[148], img.description.c_str(), 79);
  put16(s, 252, orthonormal ? 1 : 0);
  put16(s, 254, 1);
  if (orthonormal) {
    double a = R(0, 0) + R(1, 1) + R(2, 2) + 1, b, c, d;
    if (a > 0.5) {
      a = 0.5 * std::sqrt(a);
      b = 0.25 * (R(2, 1) - R(1, 2)) / a, c = 0.25 * (R(0, 2) - R(2, 0)) / a, d = 0.25 * (R(1, 0) - R(0, 1)) / a;
    } else {
      const double xd = 1 + R(0, 0) - (R(1, 1) + R(2, 2)), yd = 1 + R(1, 1) - (R(0, 0) + R(2, 2)),
                   zd = 1 + R(2, 2) - (R(0, 0) + R(1, 1));
      if (xd > 1) {
        b = 0.5 * std::sqrt(xd), c = 0.25 * (R(0, 1) + R(1, 0)) / b, d = 0.25 * (R(0, 2) + R(2, 0)) / b, a = 0.25 * (R(2, 1) - R(1, 2)) / b;
      } else if (yd > 1) {
        c = 0.5 * std::sqrt(yd), b = 0.25 * (R(0, 1) + R(1, 0)) / c, d = 0.25 * (R(1, 2) + R(2, 1)) / c, a = 0.25 * (R(0, 2) - R(2, 0)) / c;
      } else {
        d = 0.5 * std::sqrt(zd), b = 0.25 * (R(0, 2) + R(2, 0)) / d, c = 0.25 * (R(1, 2) + R(2, 1)) / d, a = 0.25 * (R(1, 0) - R(0, 1)) / d;
      }
      if (a < 0) b = -b, c = -c, d = -d;
    }
    putF(s, 256, b), putF(s, 260, c), putF(s, 264, d);
  }
  for (int r = 0; r < 3; ++r) putF(s, 268 + 4 * r, img.affine(r, 3));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) putF(s, 280 + 16 * r + 4 * c, img.affine(r, c));
  std::memcpy(&s[344], "n+1\0", 4);

  const std::size_t n = img.data.size();
  const std::size_t base = s.size();
  s.resize(base + n * (type == NiftiDatatype::Float32 ? 4 : 2));
  for (std::size_t v = 0; v < n; ++v) {
    const float x = img.data[v];
    if (type == NiftiDatatype::Float32) {
      std::memcpy(&s[base + 4 * v], &x, 4);
    } else if (quantised) {
      const double q = std::nearbyint(double(x) / step);
      if (q < -32768.0 || q > 32767.0)
        throw InputError("image to write: voxel value " + describeNumber(x) + " (index " + std::to_string(v) + ") / step " +
                         describeNumber(step) + " is outside [-32768, 32767]; int16 cannot hold it");
      const std::int16_t i = static_cast<std::int16_t>(q);
      std::memcpy(&s[base + 2 * v], &i, 2);
    } else {
      if (x != std::floor(x) || x < -32768.0f || x > 32767.0f)
        throw InputError("image to write: voxel value " + describeNumber(x) + " (index " + std::to_string(v) +
                         ") is not an integer in [-32768, 32767]; int16 cannot hold it");
      const std::int16_t i = static_cast<std::int16_t>(x);
      std::memcpy(&s[base + 2 * v], &i, 2);
    }
  }
  return s;
}

void writeNifti(const std::string& path, const Image& img, NiftiDatatype type, double step) {
  const std::string bytes = formatNifti(img, type, step);
  const bool gz = path.size() > 3 && lowerAscii(path.substr(path.size() - 3)) == ".gz";
  if (!gz) {
    writeFileAtomic(path, bytes);
    return;
  }
  AtomicFile file(path);
  gzFile f = gzopen(file.tempPath().c_str(), "wb6");
  if (!f) throw IoError(path + ": gzopen failed for the temporary file");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const unsigned chunk = static_cast<unsigned>(std::min<std::size_t>(bytes.size() - done, 1u << 30));
    if (gzwrite(f, bytes.data() + done, chunk) != static_cast<int>(chunk)) {
      int err;
      const std::string msg = gzerror(f, &err);
      gzclose(f);
      throw IoError(path + ": gzwrite failed: " + msg);
    }
    done += chunk;
  }
  if (gzclose(f) != Z_OK) throw IoError(path + ": closing the gzip stream failed");
  file.commit();
}

}  // namespace orosim::core
