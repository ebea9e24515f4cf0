// A results.json as `orosim run` writes it (docs/run.md), made by hand with the real sizes: 27
// exciters (the template's), 26 TFs, 4 key frames (two of them vowels), 20 area-function
// planes, 101 inverse steps. The numbers are smooth functions with many digits, so rounding
// shows; two speakers differ in anatomy (scale) and timing (phase).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace orosim::test {

struct FixtureOptions {
  std::string name = "speaker A";
  double scale = 1.0;   // anatomy: areas, polylines, formants scale with it
  double phase = 0.0;   // s: activation bursts shifted by it
  bool measured = true; // false: measured area function and formants null (no segmented airway)
  bool jaw = true;      // false: no jaw markers (jaw tracking errors null)
};

nlohmann::ordered_json reportFixture(const FixtureOptions& options = {});
// A second speaker: 12 % larger anatomy, bursts 60 ms later.
FixtureOptions speakerB(const std::string& name = "speaker B");
// A valid 16-bit mono WAV of a 200 Hz tone, 0.05 s at 8 kHz.
std::string fixtureWav();

}  // namespace orosim::test
