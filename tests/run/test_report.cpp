// The main job's report page and the compare page, built from a hand-made results.json with
// the real sizes (tests/run/report_fixture.h), checked as text: structure, every number
// against the JSON, figures, escaping, n/a for the optional parts. The same checks run on
// the browser's DOM in browser_report.sh.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "src/core/error.h"
#include "src/run/html.h"
#include "src/run/report.h"
#include "tests/run/html_check.h"
#include "tests/run/report_fixture.h"

using namespace orosim;
using Json = nlohmann::ordered_json;

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string o;
  for (std::size_t i = 0; i < v.size() && i < 20; ++i) o += v[i] + "\n";
  return o;
}

int count(const std::string& s, const std::string& what) { return test::occurrences(s, what); }

// The markup of the <figure id=ID> .. </figure>.
std::string figureOf(const std::string& html, const std::string& id) {
  const std::size_t b = html.find("<figure id=\"" + id + "\"");
  if (b == std::string::npos) return "";
  return html.substr(b, html.find("</figure>", b) - b);
}

std::set<std::string> keysOf(const std::string& html) {
  std::set<std::string> k;
  for (const test::StartTag& t : test::startTags(html))
    if (t.attrs.count("data-key")) k.insert(t.attrs.at("data-key"));
  return k;
}

// The page's tags balanced and its numbers those of root (at least minNumbers of them);
// returns its data-keys.
std::set<std::string> checkPage(const std::string& html, const Json& root, int minNumbers) {
  EXPECT_TRUE(test::structureProblems(html).empty()) << join(test::structureProblems(html));
  int checked = 0;
  const auto problems = test::numberProblems(html, root, &checked);
  EXPECT_TRUE(problems.empty()) << join(problems);
  EXPECT_GE(checked, minNumbers);
  return keysOf(html);
}

}  // namespace

TEST(RunReport, PageIsWellFormedAndEveryNumberIsTheJsonsRounded) {
  const Json r = test::reportFixture();
  const std::string html = run::reportHtml(r, {test::fixtureWav(), {}});
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // 6 components x 5 numbers, 2 quality rows x 6, 4 key frames x (2 + 2 x 4) + 5 overall, 4
  // phonemes x 2 plus their active muscles, 2 vowels x (1 + 9) + 1, stages, audio, summary.
  const std::set<std::string> keys = checkPage(html, r, 150);
  for (const char* k : {"registration.components.0.after_mean_mm", "registration.components.5.before_std_mm",
                        "registration.quality.1.registered.inverted", "tracking.key_frames.3.tongue.mean_mm",
                        "tracking.key_frames.2.jaw.max_mm", "tracking.tongue_std_mm", "formants.vowels.1.error_percent.2",
                        "formants.vowels.0.measured_hz.0", "formants.mean_abs_error_percent", "stages.3.seconds",
                        "audio.sample_rate_hz", "speaker.frames"})
    EXPECT_TRUE(keys.count(k)) << k;
  // Each phoneme's active muscles carry their activation.
  for (std::size_t i = 0; i < r["activations"]["per_phoneme"].size(); ++i) {
    int shown = 0;
    for (const std::string& k : keys) shown += k.rfind("activations.per_phoneme." + std::to_string(i) + ".values.", 0) == 0;
    EXPECT_EQ(shown, static_cast<int>(r["activations"]["per_phoneme"][i]["active"].size())) << i;
  }
  // Displayed rounded, the full value in data-value.
  const double after = r["registration"]["components"][0]["after_mean_mm"].get<double>();
  EXPECT_NE(html.find(">" + run::html::fixed(after, 2) + "</span>"), std::string::npos);
  EXPECT_NE(html.find("data-value=\"" + Json(after).dump() + "\""), std::string::npos);
}

TEST(RunReport, FiguresAreInlineSvgWithTheirData) {
  const Json r = test::reportFixture();
  const std::string html = run::reportHtml(r, {test::fixtureWav(), {{"an extra figure", "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><circle cx=\"5\" cy=\"5\" r=\"4\"/></svg>\n"}}});
  for (const char* id : {"fig-activations", "fig-tracking", "fig-area-function", "fig-formants", "fig-quality", "fig-midsagittal", "fig-extra-1"}) {
    const std::string f = figureOf(html, id);
    EXPECT_NE(f.find("<svg"), std::string::npos) << id;
    EXPECT_EQ(f.find("<?xml"), std::string::npos) << id;
  }
  const std::string act = figureOf(html, "fig-activations");
  EXPECT_EQ(count(act, "<polyline class=\"exciter\""), 27);
  EXPECT_EQ(count(act, "<g class=\"panel\">"), 8);  // 7 muscle groups + "other" (IH)
  for (const char* label : {">@</text>", ">i</text>", ">s</text>", ">\xca\x83</text>"}) EXPECT_NE(act.find(label), std::string::npos) << label;
  EXPECT_EQ(count(figureOf(html, "fig-area-function"), "<g class=\"panel\">"), 2);  // the two vowel TFs
  EXPECT_NE(figureOf(html, "fig-area-function").find(">measured</text>"), std::string::npos);
  EXPECT_EQ(count(figureOf(html, "fig-midsagittal"), "<g class=\"panel\">"), 4);     // the key TFs
  EXPECT_EQ(count(figureOf(html, "fig-quality"), "<g class=\"panel\">"), 2);
  EXPECT_EQ(count(figureOf(html, "fig-tracking"), "<polyline"), 2);  // tongue and jaw
  // The audio as a data URI of the WAV's bytes; no external resource anywhere.
  EXPECT_NE(html.find("<audio controls preload=\"auto\" src=\"data:audio/wav;base64," + run::html::base64(test::fixtureWav()) + "\""),
            std::string::npos);
  std::string rest = html;
  for (std::size_t p; (p = rest.find("http://www.w3.org/2000/svg")) != std::string::npos;) rest.erase(p, 26);
  EXPECT_EQ(rest.find("http:"), std::string::npos);
  EXPECT_EQ(rest.find("https:"), std::string::npos);
  EXPECT_EQ(rest.find("<link"), std::string::npos);
  EXPECT_EQ(std::regex_search(rest, std::regex("src=\"(?!data:)")), false);
  // Reproduce: config, version, checksums.
  EXPECT_NE(html.find("<section id=\"reproduce\">"), std::string::npos);
  EXPECT_NE(html.find("&quot;activation_weight&quot;: 0.001"), std::string::npos);
  EXPECT_NE(html.find("fnv:9f2a61c3b0d4e517:4193280"), std::string::npos);
  EXPECT_NE(html.find("tagged/axial_01.nii.gz"), std::string::npos);
  EXPECT_NE(html.find("orosim 0.1.0"), std::string::npos);
}

TEST(RunReport, TextIsEscaped) {
  test::FixtureOptions o;
  o.name = "Dr <b>&\"O'Neil\"";
  Json r = test::reportFixture(o);
  r["registration"]["components"][0]["name"] = "tongue</td><script>alert(1)</script>";
  r["config"]["note"] = "</pre><i>x</i>";
  const std::string html = run::reportHtml(r, {});
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_EQ(html.find("<i>"), std::string::npos);
  EXPECT_EQ(html.find("alert(1)</script>"), std::string::npos);
  EXPECT_NE(html.find("<h1>orosim report: Dr &lt;b&gt;&amp;&quot;O&#39;Neil&quot;</h1>"), std::string::npos);
  EXPECT_NE(html.find("<title>orosim report: Dr &lt;b&gt;&amp;&quot;O&#39;Neil&quot;</title>"), std::string::npos);
  EXPECT_NE(html.find("tongue&lt;/td&gt;&lt;script&gt;"), std::string::npos);
  EXPECT_TRUE(test::structureProblems(html).empty()) << join(test::structureProblems(html));
  int checked = 0;
  EXPECT_TRUE(test::numberProblems(html, r, &checked).empty());
  // The checker sees the escaped name decoded, as a browser would.
  bool found = false;
  for (const test::StartTag& t : test::startTags(html))
    if (t.name == "h1") found = t.text == "orosim report: " + o.name;
  EXPECT_TRUE(found);
}

TEST(RunReport, AbsentOptionalPartsShowNotAvailable) {
  test::FixtureOptions o;
  o.measured = false;
  o.jaw = false;
  Json r = test::reportFixture(o);
  r.erase("midsagittal");
  const std::string html = run::reportHtml(r, {});  // and no sound
  EXPECT_TRUE(test::structureProblems(html).empty()) << join(test::structureProblems(html));
  int checked = 0;
  EXPECT_TRUE(test::numberProblems(html, r, &checked).empty()) << join(test::numberProblems(html, r));
  const std::set<std::string> keys = keysOf(html);
  for (const std::string& k : keys) {
    EXPECT_EQ(k.find("measured_hz"), std::string::npos) << k;
    EXPECT_EQ(k.find("error_percent"), std::string::npos) << k;
    EXPECT_EQ(k.find(".jaw"), std::string::npos) << k;
  }
  // n/a: per vowel 3 measured + 3 errors, the mean error twice (table, summary), per key frame
  // the jaw's n, mean and max, the overall and summary jaw, the sound, the midsagittal view.
  EXPECT_GE(count(html, ">n/a</td>"), 2 * 6 + 2 + 4 * 3 + 2);
  EXPECT_NE(html.find("<p id=\"audio\" class=\"na\">n/a"), std::string::npos);
  EXPECT_NE(html.find("<figure id=\"fig-midsagittal\" class=\"absent\"><p class=\"na\">n/a</p>"), std::string::npos);
  EXPECT_EQ(figureOf(html, "fig-area-function").find(">measured</text>"), std::string::npos);
  EXPECT_EQ(count(figureOf(html, "fig-tracking"), "<polyline"), 1);  // tongue only
  // A results object missing whole sections still renders.
  Json bare = {{"format", "orosim-results"}, {"version", 1}};
  const std::string b = run::reportHtml(bare, {});
  EXPECT_TRUE(test::structureProblems(b).empty()) << join(test::structureProblems(b));
  EXPECT_GT(count(b, "n/a"), 10);
  EXPECT_THROW(run::reportHtml(Json{{"format", "something else"}}, {}), InputError);
}

TEST(RunReport, WriteReportIsAtomicAndComplete) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("orosim_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Json r = test::reportFixture();
  run::writeReport(dir.string(), r, {test::fixtureWav(), {}});
  std::ifstream in(dir / "report.html");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, run::reportHtml(r, {test::fixtureWav(), {}}));
  const auto files = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  EXPECT_EQ(files, 1);  // no temporary left
  EXPECT_THROW(run::writeReport((dir / "missing" / "deeper").string(), r, {}), Error);
  fs::remove_all(dir);
}

TEST(RunReport, CheckersCatchWhatTheyAreFor) {
  const Json r = test::reportFixture();
  std::string html = run::reportHtml(r, {});
  // A displayed number changed: found.
  const std::size_t k = html.find("data-key=\"tracking.tongue_mean_mm\"");
  ASSERT_NE(k, std::string::npos);
  const std::size_t gt = html.find('>', k), lt = html.find('<', gt);
  std::string bad = html;
  bad.replace(gt + 1, lt - gt - 1, "9.99");
  const auto p = test::numberProblems(bad, r);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("tracking.tongue_mean_mm: shows '9.99'"), std::string::npos) << p[0];
  // A key that does not resolve, and a value that differs from the JSON.
  Json other = r;
  other["tracking"]["tongue_mean_mm"] = 1.0;
  EXPECT_FALSE(test::numberProblems(html, other).empty());
  other.erase("tracking");
  EXPECT_FALSE(test::numberProblems(html, other).empty());
  // Crossed and unclosed tags.
  EXPECT_FALSE(test::structureProblems("<table><tr><td>x</tr></td></table>").empty());
  EXPECT_FALSE(test::structureProblems("<div><p>x</p>").empty());
  EXPECT_FALSE(test::structureProblems("<p>a < b</p>").empty());
  EXPECT_FALSE(test::structureProblems("<p class=x>a</p>").empty());
  EXPECT_TRUE(test::structureProblems("<p><br><svg><circle r=\"1\"/></svg></p><script>if (a<b) x();</script>").empty());
  // The browser-side checks: an unmarked figure, a console error, no summary line.
  EXPECT_FALSE(test::figureProblems("<body data-figures=\"1/1\"><svg></svg></body>", 1).empty());
  EXPECT_TRUE(test::figureProblems("<body data-figures=\"1/1\"><svg data-render=\"ok\"></svg></body>", 1).empty());
  EXPECT_FALSE(test::figureProblems("<body data-figures=\"1/1\"><svg data-render=\"ok\"></svg></body>", 2).empty());
  const std::string ok = "[1:1:0101/000000.0:INFO:CONSOLE:1] \"orosim-report: 9 of 9 figures rendered\", source: file:///r.html (1)\n";
  EXPECT_TRUE(test::consoleProblems("[x:ERROR:dbus/bus.cc:405] Failed to connect to the bus\n" + ok).empty());
  EXPECT_FALSE(test::consoleProblems(ok + "[1:1:0101/000000.0:INFO:CONSOLE:7] \"Uncaught TypeError: x\", source: file:///r.html (7)\n").empty());
  EXPECT_FALSE(test::consoleProblems("").empty());
  EXPECT_FALSE(test::consoleProblems("[1:1:0101/000000.0:INFO:CONSOLE:1] \"orosim-report: 8 of 9 figures rendered\"\n").empty());
}

TEST(RunReport, Base64MatchesTheRfcVectors) {
  EXPECT_EQ(run::html::base64(""), "");
  EXPECT_EQ(run::html::base64("f"), "Zg==");
  EXPECT_EQ(run::html::base64("fo"), "Zm8=");
  EXPECT_EQ(run::html::base64("foo"), "Zm9v");
  EXPECT_EQ(run::html::base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(run::html::base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(RunCompare, CorrelationsOfTheActivationCourses) {
  const Json a = test::reportFixture();
  // The same run: r = 1 for every exciter but IH (constant: r null).
  const Json same = run::compareJson(a, a);
  ASSERT_EQ(same["correlation"].size(), 27u);
  for (const Json& c : same["correlation"]) {
    if (c["exciter"] == "IH") {
      EXPECT_TRUE(c["r"].is_null());
      continue;
    }
    EXPECT_NEAR(c["r"].get<double>(), 1.0, 1e-12) << c["exciter"];
    EXPECT_EQ(c["samples"], 101);
  }
  // Speaker B: bursts 60 ms later, a different anatomy; one exciter renamed (in one run only).
  Json b = test::reportFixture(test::speakerB());
  b["activations"]["exciters"][26] = "OH";
  const Json j = run::compareJson(a, b);
  ASSERT_EQ(j["correlation"].size(), 28u);
  double lowest = 1;
  for (const Json& c : j["correlation"]) {
    if (c["exciter"] == "IH" || c["exciter"] == "OH") {
      EXPECT_TRUE(c["r"].is_null()) << c["exciter"];
      continue;
    }
    const double rr = c["r"].get<double>();
    EXPECT_LT(rr, 0.999) << c["exciter"];
    EXPECT_GT(rr, -1.0);
    lowest = std::min(lowest, rr);
  }
  EXPECT_LT(lowest, 0.9);
  // B at other sample times (every 20 ms): interpolated at A's times inside B's range.
  Json b2 = a;
  Json t = Json::array(), v = Json::array();
  for (std::size_t i = 0; i < 101; i += 2) t.push_back(a["activations"]["time_s"][i]), v.push_back(a["activations"]["values"][i]);
  b2["activations"]["time_s"] = t;
  b2["activations"]["values"] = v;
  const Json j2 = run::compareJson(a, b2);
  EXPECT_EQ(j2["correlation"][0]["samples"], 101);
  EXPECT_GT(j2["correlation"][0]["r"].get<double>(), 0.99);
  EXPECT_THROW(run::compareJson(a, Json::object()), InputError);
}

TEST(RunCompare, PageSetsTheRunsSideBySide) {
  test::FixtureOptions ob = test::speakerB("speaker <B>");
  ob.jaw = false;
  const Json a = test::reportFixture(), b = test::reportFixture(ob);
  const std::string html = run::compareHtml(a, b);
  const std::set<std::string> keys = checkPage(html, run::compareJson(a, b), 150);
  for (const char* k : {"a.registration.components.2.after_mean_mm", "b.registration.components.2.after_mean_mm",
                        "a.tracking.key_frames.1.tongue.mean_mm", "b.tracking.key_frames.1.tongue.mean_mm",
                        "a.formants.vowels.0.simulated_hz.1", "b.formants.vowels.0.error_percent.1", "correlation.0.r",
                        "correlation.5.mean_b"})
    EXPECT_TRUE(keys.count(k)) << k;
  for (const char* run : {"a", "b"}) {
    int shown = 0;
    for (const std::string& k : keys) shown += k.rfind(std::string(run) + ".activations.per_phoneme.", 0) == 0;
    int active = 0;
    for (const Json& p : (std::string(run) == "a" ? a : b)["activations"]["per_phoneme"]) active += p["active"].size();
    EXPECT_EQ(shown, active) << run;
    EXPECT_GT(active, 4) << run;
  }
  EXPECT_NE(html.find("<table id=\"compare-active-a\">"), std::string::npos);
  EXPECT_NE(html.find("<table id=\"compare-active-b\">"), std::string::npos);
  EXPECT_NE(html.find("speaker &lt;B&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<B>"), std::string::npos);
  // One figure, a panel per muscle group with both runs' lines: A solid, B dashed.
  const std::string f = figureOf(html, "fig-compare-activations");
  EXPECT_EQ(count(f, "<g class=\"panel\">"), 8);
  EXPECT_EQ(count(f, "data-run=\"A\""), 27);
  EXPECT_EQ(count(f, "data-run=\"B\""), 27);
  EXPECT_EQ(std::regex_search(f, std::regex("data-run=\"B\" fill=\"none\" stroke=\"#[0-9a-f]{6}\" stroke-width=\"[0-9.]+\" stroke-dasharray")), true);
  // B has no jaw markers: its jaw cells are n/a.
  EXPECT_EQ(std::regex_search(html, std::regex("data-key=\"b\\.tracking\\.[^\"]*jaw")), false);
}
