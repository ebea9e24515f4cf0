// What an inverse run reports besides the raw series: the tracking error at key time frames
// summarised as mean +- std over the targets (the first seed's Tables 3 and 4: tongue
// points and jaw markers separately), and the activation plot of the first seed's Figure 5
// (one panel per muscle group, the A/M/P segments of GG, VERT and TRANS in red, blue and
// green, the jaw and hyoid muscles too) as a self-contained SVG.
#pragma once
#include <string>
#include <vector>

#include "inverse/controller.h"
#include "src/core/svg_plot.h"

namespace orosim::inverse {

// A key frame: a time frame of the targets file (1-based: TF1 is the first row) or a time.
struct KeyFrame {
  std::string label;  // "TF8" or "t=0.25 s"
  double time = 0;    // s, on the targets' clock
  int frame = 0;      // the TF number, 0 for a time
};

// "8,10,14,23": TF numbers against the targets' sample times (frameTimes, one per row);
// InputError naming `what` for a token that is not a positive integer or a TF beyond the
// file. Empty spec: none.
std::vector<KeyFrame> parseKeyFrames(const std::string& spec, const std::vector<double>& frameTimes, const std::string& what);
// "0.1,0.25": times in s; InputError for a token that is not a finite number.
std::vector<KeyFrame> parseKeyTimes(const std::string& spec, const std::string& what);

struct ErrorStats {
  int count = 0;
  double mean = 0, std = 0, max = 0;  // std over the targets with n - 1 (0 for one target)
};
ErrorStats errorStats(const std::vector<double>& errors);

struct KeyFrameError {
  KeyFrame key;
  std::vector<double> perTarget;  // distance of each target to its trajectory at key.time, m
  ErrorStats tongue, jaw, all;    // tissue targets, marker targets, all; m
};

// The model's target positions are known at the recorded times (the start and the end of
// every step, increasing); at a key time between two they are interpolated linearly, the
// targets' positions come from the trajectories. InputError naming the key frame when its
// time is outside the recorded range. isMarker: per target, a jaw (body marker) target.
std::vector<KeyFrameError> keyFrameErrors(const std::vector<KeyFrame>& keys, const std::vector<double>& times,
                                          const std::vector<std::vector<Vec3>>& modelPositions,
                                          const Trajectories& trajectories, const std::vector<bool>& isMarker);

// Muscle-group panels of the activation plot, from the exciter names (bilateral "GGA" and
// split "GGA_L"/"GGA_R" alike): GG, VERT, TRANS (A/M/P), other tongue muscles (HG STY IL SL),
// floor of the mouth (GH MH), jaw closers (AT MT PT SM DM MP AM PM), jaw openers and hyoid
// elevators (AD PD SH ...), and "other" for every name not listed (e.g. infrahyoid exciters a
// template adds); empty panels are left out. Returns (panel title, exciter indices).
std::vector<std::pair<std::string, std::vector<int>>> activationPanels(const std::vector<std::string>& exciters);

// The figure: one panel per group, activation 0..1 against time (s), one line per exciter with a
// legend, dashed vertical lines at the key frames. times[i] and activations[i] (one value
// per exciter) per step. InputError when the sizes disagree. Each line is a polyline of class
// "exciter" with data-exciter="NAME". As a figure (to embed in a page or overlay two runs),
// as an SVG file (written atomically) and as a string.
core::svg::Figure activationFigure(const std::vector<double>& times, const std::vector<std::vector<double>>& activations,
                                   const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys,
                                   const std::string& title);
void writeActivationPlot(const std::string& path, const std::vector<double>& times,
                         const std::vector<std::vector<double>>& activations, const std::vector<std::string>& exciters,
                         const std::vector<KeyFrame>& keys, const std::string& title);
std::string activationPlotSvg(const std::vector<double>& times, const std::vector<std::vector<double>>& activations,
                              const std::vector<std::string>& exciters, const std::vector<KeyFrame>& keys,
                              const std::string& title);

}  // namespace orosim::inverse
