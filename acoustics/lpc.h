// Formants from sound by linear prediction, following the procedure of Praat's
// "To Formant (burg)" (Boersma & Weenink, Praat manual "Sound: To Formant (burg)..."):
//   1. resample to twice the formant ceiling (5500 Hz -> 11 kHz),
//   2. pre-emphasise from 50 Hz: x[i] -= exp(-2 pi F / fs) x[i-1],
//   3. frames every `timeStep` s, each a Gaussian-like window of physical length twice the
//      nominal window length (25 ms -> 50 ms), w(i) = (exp(-48 (i - mid)^2 / (N + 1)^2) - e^-12) / (1 - e^-12),
//   4. Burg's method of order 2 x maxFormants on the windowed frame,
//   5. the roots of the prediction polynomial (eigenvalues of its companion matrix), roots
//      outside the unit circle reflected in, each root z = r e^{i theta} with theta > 0 giving
//      F = theta fs / 2 pi and B = -ln(r) fs / pi; roots below 50 Hz or above ceiling - 50 Hz
//      are dropped, the rest sorted by frequency.
// Written from the method's description; the frame layout centres the frames in the signal
// as Praat does (frames fit whole inside it).
#pragma once
#include <complex>
#include <vector>

#include "acoustics/tube.h"

namespace orosim::acoustics {

struct BurgOptions {
  int maxFormants = 5;
  double ceiling = 5500.0;        // Hz (the analysis rate is twice this)
  double windowLength = 0.025;    // s, nominal (the window spans twice this)
  double timeStep = 0.01;         // s (Praat's "0" means 25 % of the window length)
  double preEmphasisFrom = 50.0;  // Hz (0: none)
  double safetyMargin = 50.0;     // Hz: roots below this or above ceiling - this are dropped
};

struct FormantFrame {
  double time;                    // s, centre of the frame in the input's time axis
  std::vector<Formant> formants;  // ascending frequency, at most maxFormants
};

// Burg's method: prediction coefficients a[1..order] of x[n] + sum_k a[k] x[n-k] = e[n]
// (returned as a[0..order-1]); `error` receives the final mean squared prediction error.
std::vector<double> burg(const std::vector<double>& x, int order, double* error = nullptr);

// Roots of z^p + a[0] z^(p-1) + ... + a[p-1] (eigenvalues of the companion matrix).
std::vector<std::complex<double>> predictorRoots(const std::vector<double>& a);

// Resonances of an all-pole model 1 / A(z) at sampling rate fs (positive frequencies only),
// with the selection rules above.
std::vector<Formant> polesToFormants(const std::vector<double>& a, double fs, double fmin, double fmax);

// Formant track of a signal sampled at fs.
std::vector<FormantFrame> formantsBurg(const std::vector<double>& x, double fs, const BurgOptions& o = {});

// The ceiling that holds `n` formants of a uniform tube of length L (m): half way between its
// n-th and (n+1)-th resonances, n c / (2 L). Praat's advice (5000 Hz for a male, 5500 Hz for
// a female voice) is this rule for 17.5 and 16 cm tracts; with too low a ceiling for the
// tract, six resonances compete for five pole pairs and the track breaks up.
double formantCeiling(double tractLength, double soundSpeed = 350.0, int n = 5);

// Mean frequency of formant `index` (0 = F1) over frames with t0 <= time <= t1 that have it;
// NaN when none has.
double meanFormant(const std::vector<FormantFrame>& frames, int index, double t0, double t1);

}  // namespace orosim::acoustics
