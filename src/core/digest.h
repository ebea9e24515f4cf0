// Content digests for fingerprints and caches: 64-bit FNV-1a of bytes, written as
// "hex:size" for files. Not cryptographic; it detects changed inputs, not tampering.
#pragma once
#include <cstdint>
#include <string>

namespace orosim::core {

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 1469598103934665603ull);
// "HEX" of fnv1a(bytes).
std::string textDigest(const std::string& bytes);
// "HEX:SIZE" of a file's bytes; throws InputError when the file cannot be read.
std::string fileDigest(const std::string& path);

}  // namespace orosim::core
