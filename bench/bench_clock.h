// Wall-clock timing shared by the benches.
#pragma once
#include <chrono>

namespace orosim::bench {
using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace orosim::bench
