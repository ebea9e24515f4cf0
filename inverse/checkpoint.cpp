#include "inverse/checkpoint.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "src/core/atomic_file.h"
#include "src/core/error.h"

namespace orosim::inverse {

namespace {

constexpr const char* kMagic = "OROSIM-INVERSE-CHECKPOINT";
constexpr std::uint32_t kVersion = 1;

class Out {
 public:
  explicit Out(std::ostream& s) : s_(s) {}
  void u64(std::uint64_t v) { s_.write(reinterpret_cast<const char*>(&v), sizeof v); }
  void f64(double v) { s_.write(reinterpret_cast<const char*>(&v), sizeof v); }
  void str(const std::string& v) {
    u64(v.size());
    s_.write(v.data(), static_cast<std::streamsize>(v.size()));
  }
  void vec(const std::vector<double>& v) {
    u64(v.size());
    s_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  }
  void vec(const Eigen::VectorXd& v) {
    u64(static_cast<std::uint64_t>(v.size()));
    s_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  }
  void sparse(const fem::SparseMatrix& m) {
    fem::SparseMatrix c = m;
    c.makeCompressed();
    u64(static_cast<std::uint64_t>(c.rows()));
    u64(static_cast<std::uint64_t>(c.cols()));
    u64(static_cast<std::uint64_t>(c.nonZeros()));
    for (Eigen::Index j = 0; j <= c.outerSize(); ++j) u64(static_cast<std::uint64_t>(c.outerIndexPtr()[j]));
    for (Eigen::Index k = 0; k < c.nonZeros(); ++k) u64(static_cast<std::uint64_t>(c.innerIndexPtr()[k]));
    for (Eigen::Index k = 0; k < c.nonZeros(); ++k) f64(c.valuePtr()[k]);
  }

 private:
  std::ostream& s_;
};

class In {
 public:
  In(const std::string& bytes, const std::string& path) : b_(bytes), path_(path) {}
  std::uint64_t u64() {
    std::uint64_t v;
    take(&v, sizeof v);
    return v;
  }
  double f64() {
    double v;
    take(&v, sizeof v);
    return v;
  }
  std::string str() {
    const std::uint64_t n = count(1);
    std::string v(n, '\0');
    take(v.data(), n);
    return v;
  }
  std::vector<double> vec() {
    const std::uint64_t n = count(sizeof(double));
    std::vector<double> v(n);
    take(v.data(), n * sizeof(double));
    return v;
  }
  Eigen::VectorXd evec() {
    const std::vector<double> v = vec();
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  fem::SparseMatrix sparse() {
    const auto rows = static_cast<Eigen::Index>(u64()), cols = static_cast<Eigen::Index>(u64());
    const std::uint64_t nnz = u64();
    if (nnz > (b_.size() - pos_) / 8) fail("a sparse matrix larger than the file");
    fem::SparseMatrix m(rows, cols);
    m.resizeNonZeros(static_cast<Eigen::Index>(nnz));
    for (Eigen::Index j = 0; j <= cols; ++j) m.outerIndexPtr()[j] = static_cast<int>(u64());
    for (std::uint64_t k = 0; k < nnz; ++k) m.innerIndexPtr()[k] = static_cast<int>(u64());
    for (std::uint64_t k = 0; k < nnz; ++k) m.valuePtr()[k] = f64();
    if (m.outerIndexPtr()[cols] != static_cast<int>(nnz)) fail("an inconsistent sparse matrix");
    return m;
  }
  bool atEnd() const { return pos_ == b_.size(); }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_ + ": not a usable inverse checkpoint (" + what + " at byte " + std::to_string(pos_) + ")");
  }

 private:
  std::uint64_t count(std::size_t unit) {
    const std::uint64_t n = u64();
    if (n > (b_.size() - pos_) / unit) fail("a length beyond the end of the file");
    return n;
  }
  void take(void* dst, std::size_t n) {
    if (n > b_.size() - pos_) fail("truncated");
    std::memcpy(dst, b_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& b_;
  std::string path_;
  std::size_t pos_ = 0;
};

}  // namespace

void writeCheckpoint(const std::string& path, const Checkpoint& c) {
  core::writeFileAtomicBinary(path, [&](std::ostream& s) {
    Out o(s);
    o.str(kMagic);
    o.u64(kVersion);
    o.str(c.fingerprint);
    const model::CoupledModel::Snapshot& m = c.model;
    o.vec(m.x);
    o.vec(m.v);
    o.f64(m.t);
    o.vec(m.pressure);
    o.vec(m.bodies);
    o.vec(m.activations);
    o.vec(m.auxiliary);
    o.vec(m.cache.x);
    o.vec(m.cache.f);
    o.sparse(m.cache.K);
    o.vec(m.couplingMultipliers);
    o.vec(c.controller.aPrev);
    o.u64(static_cast<std::uint64_t>(c.controller.steps));
    o.u64(c.blocks.size());
    for (const auto& [k, v] : c.blocks) {
      o.str(k);
      o.vec(v);
    }
    o.u64(c.texts.size());
    for (const auto& [k, v] : c.texts) {
      o.str(k);
      o.u64(v.size());
      for (const std::string& t : v) o.str(t);
    }
    o.str("END");
  });
}

Checkpoint readCheckpoint(const std::string& path, const std::string& expected) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the inverse checkpoint");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  In in(bytes, path);
  if (in.str() != kMagic) in.fail("no checkpoint header");
  const std::uint64_t version = in.u64();
  if (version != kVersion) in.fail("format version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
  Checkpoint c;
  c.fingerprint = in.str();
  if (!expected.empty() && c.fingerprint != expected)
    throw InputError(path + ": the checkpoint belongs to another run (it was started with\n  " + c.fingerprint +
                     "\nthis run is\n  " + expected + "\n); remove it or rerun with the same inputs");
  model::CoupledModel::Snapshot& m = c.model;
  m.x = in.evec();
  m.v = in.evec();
  m.t = in.f64();
  m.pressure = in.vec();
  m.bodies = in.vec();
  m.activations = in.vec();
  m.auxiliary = in.vec();
  m.cache.x = in.evec();
  m.cache.f = in.evec();
  m.cache.K = in.sparse();
  m.couplingMultipliers = in.evec();
  c.controller.aPrev = in.vec();
  c.controller.steps = static_cast<int>(in.u64());
  const std::uint64_t nb = in.u64();
  for (std::uint64_t i = 0; i < nb; ++i) {
    std::string k = in.str();
    c.blocks[k] = in.vec();
  }
  const std::uint64_t nt = in.u64();
  for (std::uint64_t i = 0; i < nt; ++i) {
    std::string k = in.str();
    const std::uint64_t n = in.u64();
    if (n > bytes.size()) in.fail("a text list longer than the file");
    std::vector<std::string> v;
    for (std::uint64_t j = 0; j < n; ++j) v.push_back(in.str());
    c.texts[k] = std::move(v);
  }
  if (in.str() != "END" || !in.atEnd()) in.fail("no end marker");
  return c;
}

}  // namespace orosim::inverse
