// The one JSON entry point for orosim's readers: text in, a nlohmann value out, and every
// way the parser can refuse the text (malformed syntax, a number beyond double's range)
// turned into an InputError naming the file and, where the parser knows it, the line.
#pragma once
#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "src/core/error.h"

namespace orosim::core {

// 1-based line of byte offset `byte` in `text` (offsets past the end give the last line).
long lineOfByte(const std::string& text, std::size_t byte);

// Parses `text`, read from `src`, as JSON. Json is nlohmann::json or nlohmann::ordered_json.
template <class Json = nlohmann::json>
Json parseJsonText(const std::string& text, const std::string& src) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann reports the byte just past the offending token.
    throw InputError(src, lineOfByte(text, e.byte == 0 ? 0 : e.byte - 1), std::string("not valid JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    // out_of_range 406: a number that overflows double. No position is reported.
    throw InputError(src + ": not valid JSON: " + e.what());
  }
}

}  // namespace orosim::core
