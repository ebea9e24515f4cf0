// Checks of a report page, as written and as a browser's dumped DOM: tag structure, every
// displayed number against the JSON it came from, the figure-check marks the page's script
// leaves, and chromium's console log. Each returns the problems found (empty: none), so the
// gtests and the browser check share one implementation independent of src/run.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace orosim::test {

struct StartTag {
  std::string name;                            // lower case
  std::map<std::string, std::string> attrs;    // values entity-decoded
  std::string text;                            // the text after it up to the next tag, decoded
};

// How often `what` occurs in text.
int occurrences(const std::string& text, const std::string& what);
// The start tags in document order (comments, doctype, script and style content skipped).
std::vector<StartTag> startTags(const std::string& html);
// Every element closed in order: unbalanced or crossed tags, a stray close tag, an attribute
// without quotes, an unterminated tag. Void elements (meta, br, source, ...) and self-closed
// SVG elements need no end tag.
std::vector<std::string> structureProblems(const std::string& html);
// Each element with data-key: the key resolves in root (dots: object keys and array
// indices) to a number, data-value parses to that number exactly, and the text is the number
// with data-decimals digits (std::fixed). `checked` receives the count.
std::vector<std::string> numberProblems(const std::string& html, const nlohmann::ordered_json& root, int* checked = nullptr);
// In the DOM after the page's script ran: every <svg> marked data-render="ok", and <body>
// data-figures="N/N" with N the number of <svg> elements, which must be expectedFigures.
std::vector<std::string> figureProblems(const std::string& dom, int expectedFigures);
// chromium --enable-logging=stderr: every console line of the page (chromium logs them all
// at INFO, errors and uncaught exceptions included) is a problem, except the page's own
// summary "orosim-report: N of N figures rendered", which must be there (else the log was
// not captured and the check would be blind).
std::vector<std::string> consoleProblems(const std::string& stderrText);

}  // namespace orosim::test
