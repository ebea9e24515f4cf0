// The browser test's helper (tests/run/browser_report.sh):
//   report_browser_check write DIR [--tamper]   the fixture's results.json, report.html,
//       compare.json and compare.html into DIR; with --tamper the report gets three faults
//       (a script error, a figure that draws nothing, a displayed number that is wrong)
//   report_browser_check check JSON HTML DOM STDERR   the DOM chromium dumped of HTML (its
//       stderr log alongside) against JSON: console clean, every figure rendered, every
//       number shown equal to the JSON's, rounded as the page says.
// Exit 0 when all is well, 1 with one line per problem otherwise, 2 on bad usage.
#include <fstream>
#include <iostream>
#include <sstream>

#include "src/run/report.h"
#include "tests/run/html_check.h"
#include "tests/run/report_fixture.h"

namespace {

using namespace orosim;
using Json = nlohmann::ordered_json;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string tamper(std::string html) {
  // A displayed number that is not the JSON's.
  const std::size_t k = html.find("data-key=\"tracking.tongue_mean_mm\"");
  const std::size_t gt = html.find('>', k), lt = html.find('<', gt);
  html.replace(gt + 1, lt - gt - 1, "7.77");
  // A figure that draws nothing, and a script error.
  const std::size_t end = html.rfind("<script>");
  html.insert(end, "<figure id=\"fig-empty\"><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"50\"></svg></figure>\n"
                   "<script>document.getElementById('no-such-element').textContent = 'x';</script>\n");
  return html;
}

int write(const std::string& dir, bool tampered) {
  test::FixtureOptions ob = test::speakerB("speaker B <&\">");
  ob.measured = false;
  const Json a = test::reportFixture(), b = test::reportFixture(ob);
  std::string report = run::reportHtml(a, {test::fixtureWav(), {}});
  if (tampered) report = tamper(report);
  spit(dir + "/results.json", a.dump(2) + "\n");
  spit(dir + "/report.html", report);
  spit(dir + "/compare.json", run::compareJson(a, b).dump(2) + "\n");
  spit(dir + "/compare.html", run::compareHtml(a, b));
  return 0;
}

int check(const std::string& jsonPath, const std::string& htmlPath, const std::string& domPath, const std::string& errPath) {
  const Json root = Json::parse(slurp(jsonPath));
  const std::string html = slurp(htmlPath), dom = slurp(domPath), err = slurp(errPath);
  std::vector<std::string> problems;
  if (dom.find("</html>") == std::string::npos) problems.push_back("dom: no </html> (did chromium dump the page?)");
  for (const std::string& p : test::consoleProblems(err)) problems.push_back(p);
  const int figures = test::occurrences(html, "<svg");
  for (const std::string& p : test::figureProblems(dom, figures)) problems.push_back("figures: " + p);
  int inPage = 0, inDom = 0;
  test::numberProblems(html, root, &inPage);
  for (const std::string& p : test::numberProblems(dom, root, &inDom)) problems.push_back("numbers: " + p);
  if (inDom != inPage)
    problems.push_back("numbers: the DOM has " + std::to_string(inDom) + " data-key elements, the page " + std::to_string(inPage));
  for (const std::string& p : problems) std::cout << "FAIL " << p << "\n";
  std::cout << htmlPath << ": " << figures << " figures, " << inDom << " numbers checked in the browser's DOM, " << problems.size()
            << " problem(s)\n";
  return problems.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "write" && (argc == 3 || (argc == 4 && std::string(argv[3]) == "--tamper")))
      return write(argv[2], argc == 4);
    if (mode == "check" && argc == 6) return check(argv[2], argv[3], argv[4], argv[5]);
    std::cerr << "usage: report_browser_check write DIR [--tamper] | check JSON HTML DOM STDERR\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "report_browser_check: " << e.what() << "\n";
    return 1;
  }
}
