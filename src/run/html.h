// The pieces the report and the compare page are made of: numbers that carry their place in
// the JSON (data-key, data-value at full precision, data-decimals, the rounded text), text
// escaping, base64 data URIs, the page head with its style and the foot with the figure check.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/core/svg_plot.h"

namespace orosim::run::html {

using Json = nlohmann::ordered_json;

// Text and attribute escaping (< > & " ').
std::string escape(const std::string& text);
// A value's text for display: strings as they are, numbers and the rest as JSON.
std::string text(const Json& value);

// "registration.components.0.after_mean_mm": object keys and array indices joined by dots.
// nullptr when a step is missing (or the key contains no such member).
const Json* resolve(const Json& root, const std::string& path);
// j[key], or a null value when j is not an object or has no such key.
const Json& member(const Json& j, const std::string& key);

// v with `decimals` digits after the point ("-0.00" stays as printf prints it).
std::string fixed(double v, int decimals);

// <TAG class="num" data-key="PATH" data-value="FULL" data-decimals="D">ROUNDED</TAG> for a
// number at PATH in root; <TAG class="na">n/a</TAG> when PATH is missing, null or not a number.
std::string number(const Json& root, const std::string& path, int decimals, const std::string& tag = "td");
// "MEAN +- STD" in one cell (two numbers, each with its key); n/a when the mean is missing.
std::string meanStd(const Json& root, const std::string& meanPath, const std::string& stdPath, int decimals);
// A plain text cell, escaped.
std::string cell(const std::string& text, const std::string& tag = "td");
std::string naCell(const std::string& tag = "td");

// The active muscles of the phoneme at phonemePath ({"active": [names], "values": [per
// exciter]}): "GGP (0.42), HG (0.31)", each activation a number span keyed
// PHONEMEPATH.values.K (K: the name's index in exciters); "none" when the list is empty.
std::string activeMuscles(const Json& root, const std::string& phonemePath, const std::vector<std::string>& exciters);

std::string base64(const std::string& bytes);

// An SVG document for inline use: without an XML declaration; the figure class is kept.
std::string inlineSvg(const std::string& svgDocument);
// <figure id=ID>SVG<figcaption>CAPTION</figcaption></figure>; a figure without panels is
// replaced by a note that the data is absent (n/a).
std::string figure(const std::string& id, const core::svg::Figure& fig, const std::string& caption);
std::string figure(const std::string& id, const std::string& svgDocument, const std::string& caption);

// <!DOCTYPE html> .. <body>: charset, title, the inline style sheet.
std::string pageStart(const std::string& title);
// The inline figure check and </body></html>. The script marks every <svg> with
// data-render="ok" (drawn: a non-empty box on the page and at least one drawn data element)
// or "failed", writes data-figures="OK/ALL" on <body> and logs one console line; the page
// works without it.
std::string pageEnd();

// Numeric vectors out of JSON; null and non-numeric entries become NaN.
std::vector<double> doubles(const Json& array);

}  // namespace orosim::run::html
