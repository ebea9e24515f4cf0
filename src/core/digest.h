// Content digests for fingerprints and caches: 64-bit FNV-1a of bytes, written as
// "hex:size" for files. Not cryptographic; it detects changed inputs, not tampering.
#pragma once
#include <cstdint>
#include <string>

namespace orosim::core {

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 14695981039346656037ull);
// "HEX" of fnv1a(bytes). (The offset basis is the published 14695981039346656037; the inverse
// checkpoint fingerprint used to drop its last digit.)
std::string textDigest(const std::string& bytes);
// "HEX:SIZE" of a file's bytes; throws InputError when the file cannot be read.
std::string fileDigest(const std::string& path);

}  // namespace orosim::core
