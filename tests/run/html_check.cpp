#include "tests/run/html_check.h"

#include <cctype>
#include <iomanip>
#include <regex>
#include <set>
#include <sstream>

namespace orosim::test {

namespace {

using Json = nlohmann::ordered_json;

void utf8(std::string& o, unsigned long c) {
  if (c < 0x80) {
    o += static_cast<char>(c);
  } else if (c < 0x800) {
    o += static_cast<char>(0xC0 | (c >> 6)), o += static_cast<char>(0x80 | (c & 63));
  } else if (c < 0x10000) {
    o += static_cast<char>(0xE0 | (c >> 12)), o += static_cast<char>(0x80 | ((c >> 6) & 63)), o += static_cast<char>(0x80 | (c & 63));
  } else {
    o += static_cast<char>(0xF0 | (c >> 18)), o += static_cast<char>(0x80 | ((c >> 12) & 63));
    o += static_cast<char>(0x80 | ((c >> 6) & 63)), o += static_cast<char>(0x80 | (c & 63));
  }
}

std::string decode(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t semi = s[i] == '&' ? s.find(';', i) : std::string::npos;
    if (semi == std::string::npos || semi - i > 10) {
      o += s[i];
      continue;
    }
    const std::string e = s.substr(i + 1, semi - i - 1);
    if (e == "lt") o += '<';
    else if (e == "gt") o += '>';
    else if (e == "amp") o += '&';
    else if (e == "quot") o += '"';
    else if (e == "apos") o += '\'';
    else if (e == "nbsp") utf8(o, 0xA0);
    else if (e.size() > 1 && e[0] == '#' && (e[1] == 'x' || e[1] == 'X')) utf8(o, std::stoul(e.substr(2), nullptr, 16));
    else if (e.size() > 1 && e[0] == '#') utf8(o, std::stoul(e.substr(1)));
    else {
      o += s[i];
      continue;
    }
    i = semi;
  }
  return o;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct Token {
  enum Kind { Start, End } kind;
  std::string name;
  std::map<std::string, std::string> attrs;
  bool selfClosed = false;
  std::size_t offset = 0, end = 0;  // of '<' and after '>'
};

// Tokens of the document; problems (unterminated or malformed tags) appended to `problems`.
std::vector<Token> tokens(const std::string& h, std::vector<std::string>* problems) {
  std::vector<Token> out;
  auto problem = [&](std::size_t at, const std::string& what) {
    if (problems) problems->push_back("line " + std::to_string(1 + std::count(h.begin(), h.begin() + std::min(at, h.size()), '\n')) + ": " + what);
  };
  std::size_t pos = 0;
  while (pos < h.size()) {
    const std::size_t lt = h.find('<', pos);
    if (lt == std::string::npos) break;
    if (h.compare(lt, 4, "<!--") == 0) {
      const std::size_t e = h.find("-->", lt + 4);
      if (e == std::string::npos) return problem(lt, "unterminated comment"), out;
      pos = e + 3;
      continue;
    }
    if (h.compare(lt, 2, "<!") == 0 || h.compare(lt, 2, "<?") == 0) {
      const std::size_t e = h.find('>', lt);
      if (e == std::string::npos) return problem(lt, "unterminated declaration"), out;
      pos = e + 1;
      continue;
    }
    Token t;
    t.offset = lt;
    std::size_t i = lt + 1;
    t.kind = Token::Start;
    if (i < h.size() && h[i] == '/') t.kind = Token::End, ++i;
    if (i >= h.size() || !std::isalpha(static_cast<unsigned char>(h[i]))) {
      problem(lt, "a '<' that starts no tag (unescaped text?)");
      pos = lt + 1;
      continue;
    }
    const std::size_t n0 = i;
    while (i < h.size() && (std::isalnum(static_cast<unsigned char>(h[i])) || h[i] == '-' || h[i] == ':')) ++i;
    t.name = lower(h.substr(n0, i - n0));
    bool closed = false;
    while (i < h.size()) {
      while (i < h.size() && std::isspace(static_cast<unsigned char>(h[i]))) ++i;
      if (i >= h.size()) break;
      if (h[i] == '>') {
        closed = true, ++i;
        break;
      }
      if (h.compare(i, 2, "/>") == 0) {
        closed = true, t.selfClosed = true, i += 2;
        break;
      }
      const std::size_t a0 = i;
      while (i < h.size() && !std::isspace(static_cast<unsigned char>(h[i])) && h[i] != '=' && h[i] != '>' && h[i] != '/') ++i;
      if (i == a0) {
        problem(i, "stray '" + std::string(1, h[i]) + "' in <" + t.name + ">");
        ++i;
        continue;
      }
      const std::string an = lower(h.substr(a0, i - a0));
      std::string value;
      if (i < h.size() && h[i] == '=') {
        ++i;
        if (i < h.size() && (h[i] == '"' || h[i] == '\'')) {
          const char q = h[i];
          const std::size_t e = h.find(q, i + 1);
          if (e == std::string::npos) return problem(a0, "unterminated attribute " + an), out;
          value = decode(h.substr(i + 1, e - i - 1));
          i = e + 1;
        } else {
          problem(a0, "attribute " + an + " of <" + t.name + "> without quotes");
          const std::size_t v0 = i;
          while (i < h.size() && !std::isspace(static_cast<unsigned char>(h[i])) && h[i] != '>') ++i;
          value = decode(h.substr(v0, i - v0));
        }
      }
      t.attrs[an] = value;
    }
    if (!closed) return problem(lt, "unterminated tag <" + t.name + ">"), out;
    t.end = i;
    out.push_back(t);
    pos = i;
    if (t.kind == Token::Start && !t.selfClosed && (t.name == "script" || t.name == "style")) {
      const std::size_t e = lower(h.substr(i)).find("</" + t.name);
      if (e == std::string::npos) return problem(lt, "unterminated <" + t.name + ">"), out;
      pos = i + e;
    }
  }
  return out;
}

// Deliberately not src/run/html.h's resolve: the check must not share the producer's bugs.
const Json* resolvePath(const Json& root, const std::string& path) {
  const Json* j = &root;
  std::stringstream ss(path);
  std::string step;
  while (std::getline(ss, step, '.')) {
    if (j->is_object()) {
      if (!j->contains(step)) return nullptr;
      j = &(*j)[step];
    } else if (j->is_array()) {
      if (step.empty() || step.find_first_not_of("0123456789") != std::string::npos) return nullptr;
      const std::size_t i = std::stoul(step);
      if (i >= j->size()) return nullptr;
      j = &(*j)[i];
    } else {
      return nullptr;
    }
  }
  return j;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

}  // namespace

int occurrences(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::vector<StartTag> startTags(const std::string& h) {
  std::vector<StartTag> out;
  for (const Token& t : tokens(h, nullptr)) {
    if (t.kind != Token::Start) continue;
    StartTag s{t.name, t.attrs, ""};
    const std::size_t next = h.find('<', t.end);
    s.text = decode(h.substr(t.end, (next == std::string::npos ? h.size() : next) - t.end));
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> structureProblems(const std::string& h) {
  static const std::set<std::string> voids = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"};
  std::vector<std::string> problems;
  std::vector<std::pair<std::string, std::size_t>> stack;
  auto lineOf = [&](std::size_t at) { return std::to_string(1 + std::count(h.begin(), h.begin() + at, '\n')); };
  for (const Token& t : tokens(h, &problems)) {
    if (t.kind == Token::Start) {
      if (!t.selfClosed && !voids.count(t.name)) stack.push_back({t.name, t.offset});
      continue;
    }
    if (voids.count(t.name)) {
      problems.push_back("line " + lineOf(t.offset) + ": end tag of the void element " + t.name);
    } else if (stack.empty()) {
      problems.push_back("line " + lineOf(t.offset) + ": </" + t.name + "> closes nothing");
    } else if (stack.back().first != t.name) {
      problems.push_back("line " + lineOf(t.offset) + ": </" + t.name + "> closes <" + stack.back().first + "> of line " +
                         lineOf(stack.back().second));
      stack.pop_back();
    } else {
      stack.pop_back();
    }
  }
  for (const auto& [name, at] : stack) problems.push_back("line " + lineOf(at) + ": <" + name + "> is never closed");
  return problems;
}

std::vector<std::string> numberProblems(const std::string& h, const Json& root, int* checked) {
  std::vector<std::string> problems;
  int n = 0;
  for (const StartTag& t : startTags(h)) {
    const auto k = t.attrs.find("data-key");
    if (k == t.attrs.end()) continue;
    ++n;
    const std::string& key = k->second;
    const Json* v = resolvePath(root, key);
    if (!v) {
      problems.push_back(key + ": not in the JSON");
      continue;
    }
    if (!v->is_number()) {
      problems.push_back(key + ": " + v->dump() + " is not a number");
      continue;
    }
    const auto dv = t.attrs.find("data-value"), dd = t.attrs.find("data-decimals");
    if (dv == t.attrs.end() || dd == t.attrs.end()) {
      problems.push_back(key + ": data-value or data-decimals missing");
      continue;
    }
    const Json parsed = Json::parse(dv->second, nullptr, false);
    if (parsed.is_discarded() || !parsed.is_number() || parsed.get<double>() != v->get<double>())
      problems.push_back(key + ": data-value " + dv->second + " but the JSON has " + v->dump());
    std::ostringstream expect;
    expect << std::fixed << std::setprecision(std::stoi(dd->second)) << v->get<double>();
    if (trim(t.text) != expect.str())
      problems.push_back(key + ": shows '" + trim(t.text) + "', the JSON's " + v->dump() + " to " + dd->second + " decimals is " + expect.str());
  }
  if (checked) *checked = n;
  return problems;
}

std::vector<std::string> figureProblems(const std::string& dom, int expected) {
  std::vector<std::string> problems;
  int svgs = 0;
  std::string figures;
  bool body = false;
  for (const StartTag& t : startTags(dom)) {
    if (t.name == "body") {
      body = true;
      const auto f = t.attrs.find("data-figures");
      figures = f == t.attrs.end() ? "(none)" : f->second;
    }
    if (t.name != "svg") continue;
    ++svgs;
    const auto r = t.attrs.find("data-render");
    if (r == t.attrs.end() || r->second != "ok")
      problems.push_back("figure " + std::to_string(svgs) + ": data-render=" + (r == t.attrs.end() ? "(none: the check did not run)" : r->second) +
                         (t.attrs.count("data-drawn") ? ", " + t.attrs.at("data-drawn") + " drawn elements" : ""));
  }
  if (!body) problems.push_back("no <body>");
  if (svgs != expected) problems.push_back(std::to_string(svgs) + " <svg> elements, expected " + std::to_string(expected));
  const std::string all = std::to_string(svgs) + "/" + std::to_string(svgs);
  if (figures != all) problems.push_back("<body data-figures=\"" + figures + "\">, expected " + all);
  return problems;
}

std::vector<std::string> consoleProblems(const std::string& err) {
  std::vector<std::string> problems;
  static const std::regex summary("\"orosim-report: ([0-9]+) of ([0-9]+) figures rendered\"");
  bool seen = false;
  std::istringstream in(err);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(":CONSOLE") == std::string::npos) continue;
    std::smatch m;
    if (std::regex_search(line, m, summary) && m[1] == m[2] && !seen) {
      seen = true;
      continue;
    }
    problems.push_back("console: " + line);
  }
  if (!seen) problems.push_back("no console line \"orosim-report: N of N figures rendered\" (console log not captured, or a figure failed)");
  return problems;
}

}  // namespace orosim::test
