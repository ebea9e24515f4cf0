#include "src/core/digest.h"

#include <fstream>
#include <iterator>
#include <sstream>

#include "src/core/error.h"

namespace orosim::core {

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string textDigest(const std::string& bytes) {
  std::ostringstream s;
  s << std::hex << fnv1a(bytes);
  return s.str();
}

std::string fileDigest(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot be read (for its digest)");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw InputError(path + ": read error (for its digest)");
  return textDigest(bytes) + ":" + std::to_string(bytes.size());
}

}  // namespace orosim::core
