#include "src/run/html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace orosim::run::html {

std::string escape(const std::string& t) { return core::svg::escape(t); }

std::string text(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

const Json& member(const Json& j, const std::string& key) {
  static const Json null;
  if (!j.is_object()) return null;
  const auto it = j.find(key);
  return it == j.end() ? null : *it;
}

const Json* resolve(const Json& root, const std::string& path) {
  const Json* j = &root;
  std::size_t b = 0;
  while (b <= path.size()) {
    const std::size_t e = std::min(path.find('.', b), path.size());
    const std::string step = path.substr(b, e - b);
    if (j->is_object()) {
      const auto it = j->find(step);
      if (it == j->end()) return nullptr;
      j = &*it;
    } else if (j->is_array()) {
      if (step.empty() || step.find_first_not_of("0123456789") != std::string::npos) return nullptr;
      const std::size_t i = std::stoul(step);
      if (i >= j->size()) return nullptr;
      j = &(*j)[i];
    } else {
      return nullptr;
    }
    b = e + 1;
  }
  return j;
}

std::string fixed(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string naCell(const std::string& tag) { return "<" + tag + " class=\"na\">n/a</" + tag + ">"; }

std::string cell(const std::string& t, const std::string& tag) { return "<" + tag + ">" + escape(t) + "</" + tag + ">"; }

std::string number(const Json& root, const std::string& path, int decimals, const std::string& tag) {
  const Json* v = resolve(root, path);
  if (!v || !v->is_number()) return naCell(tag);
  const double d = v->get<double>();
  if (!std::isfinite(d)) return naCell(tag);
  return "<" + tag + " class=\"num\" data-key=\"" + escape(path) + "\" data-value=\"" + escape(v->dump()) +
         "\" data-decimals=\"" + std::to_string(decimals) + "\">" + fixed(d, decimals) + "</" + tag + ">";
}

std::string meanStd(const Json& root, const std::string& meanPath, const std::string& stdPath, int decimals) {
  const Json* m = resolve(root, meanPath);
  if (!m || !m->is_number()) return naCell();
  return "<td>" + number(root, meanPath, decimals, "span") + " &#177; " + number(root, stdPath, decimals, "span") + "</td>";
}

std::string activeMuscles(const Json& root, const std::string& phonemePath, const std::vector<std::string>& exciters) {
  static const Json none;
  const Json* ph = resolve(root, phonemePath);
  const Json& active = ph ? member(*ph, "active") : none;
  if (!active.is_array() || active.empty()) return "none";
  std::string o;
  for (std::size_t k = 0; k < active.size(); ++k) {
    const std::string name = active[k].is_string() ? active[k].get<std::string>() : "?";
    o += (k ? ", " : "") + escape(name);
    const auto e = std::find(exciters.begin(), exciters.end(), name);
    if (e != exciters.end()) o += " (" + number(root, phonemePath + ".values." + std::to_string(e - exciters.begin()), 2, "span") + ")";
  }
  return o;
}

std::string base64(const std::string& bytes) {
  static const char* A = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    o += A[v >> 18], o += A[(v >> 12) & 63], o += A[(v >> 6) & 63], o += A[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    o += A[v >> 18], o += A[(v >> 12) & 63], o += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    o += A[v >> 18], o += A[(v >> 12) & 63], o += A[(v >> 6) & 63], o += '=';
  }
  return o;
}

std::string inlineSvg(const std::string& doc) {
  std::size_t b = 0;
  if (doc.compare(0, 5, "<?xml") == 0) b = doc.find("?>") == std::string::npos ? 0 : doc.find("?>") + 2;
  b = doc.find("<svg", b);
  return b == std::string::npos ? std::string() : doc.substr(b);
}

std::string figure(const std::string& id, const core::svg::Figure& fig, const std::string& caption) {
  if (fig.panels.empty())
    return "<figure id=\"" + escape(id) + "\" class=\"absent\"><p class=\"na\">n/a</p><figcaption>" + escape(caption) +
           " (no data in results.json)</figcaption></figure>\n";
  core::svg::Figure f = fig;
  f.xmlDeclaration = false;
  return figure(id, core::svg::render(f), caption);
}

std::string figure(const std::string& id, const std::string& svg, const std::string& caption) {
  return "<figure id=\"" + escape(id) + "\">\n" + inlineSvg(svg) + "<figcaption>" + escape(caption) + "</figcaption></figure>\n";
}

std::string pageStart(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(title) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;margin:1.5em auto;max-width:1500px;padding:0 1em;color:#222}\n"
         "h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\n"
         "table{border-collapse:collapse;margin:.6em 0}th,td{border:1px solid #ccc;padding:.2em .5em;text-align:left}\n"
         "th{background:#f2f2f2}td.num,span.num{font-variant-numeric:tabular-nums}td.num{text-align:right}\n"
         ".na{color:#999}figure{margin:1em 0}figure svg{max-width:100%;height:auto}figcaption{font-size:.9em;color:#444}\n"
         "pre{background:#f7f7f7;border:1px solid #ddd;padding:.6em;overflow:auto;max-height:30em}\n"
         "nav a{margin-right:1em}.side{display:flex;gap:2em;flex-wrap:wrap}\n"
         "</style>\n</head>\n<body>\n";
}

std::string pageEnd() {
  return "<script>\n"
         "(function () {\n"
         "  var svgs = document.querySelectorAll('svg'), ok = 0;\n"
         "  for (var i = 0; i < svgs.length; i++) {\n"
         "    var s = svgs[i], r = s.getBoundingClientRect(), drawn = 0;\n"
         "    var items = s.querySelectorAll('polyline, polygon, path, circle, rect');\n"
         "    for (var k = 0; k < items.length; k++) {\n"
         "      if (items[k].getAttribute('width') === '100%') continue;\n"
         "      var b = items[k].getBBox();\n"
         "      if (b.width > 0 || b.height > 0) drawn++;\n"
         "    }\n"
         "    var good = r.width > 0 && r.height > 0 && drawn > 0;\n"
         "    s.setAttribute('data-render', good ? 'ok' : 'failed');\n"
         "    s.setAttribute('data-drawn', String(drawn));\n"
         "    if (good) ok++;\n"
         "    else console.error('orosim-report: figure ' + (i + 1) + ' did not render (box ' + r.width + 'x' + r.height +\n"
         "                       ', ' + drawn + ' drawn elements)');\n"
         "  }\n"
         "  document.body.setAttribute('data-figures', ok + '/' + svgs.length);\n"
         "  console.log('orosim-report: ' + ok + ' of ' + svgs.length + ' figures rendered');\n"
         "})();\n"
         "</script>\n</body>\n</html>\n";
}

std::vector<double> doubles(const Json& a) {
  std::vector<double> out;
  if (!a.is_array()) return out;
  for (const Json& v : a) out.push_back(v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN());
  return out;
}

}  // namespace orosim::run::html
