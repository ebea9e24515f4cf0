// Band-limited sample-rate conversion for the acoustics: integer decimation of the solver's
// internal rate to the output rate, and arbitrary-ratio resampling (the 11 kHz analysis rate
// of LPC formants). Both are linear-phase FIR filters built from Kaiser-windowed sincs, so
// the output is time-aligned with the input (sample n of the output sits at n / fsOut).
#pragma once
#include <vector>

namespace orosim::acoustics {

// Zeroth-order modified Bessel function of the first kind (for the Kaiser window).
double besselI0(double x);

// Linear-phase low-pass FIR, odd length `taps`, cutoff `cutoff` in cycles per sample
// (0 < cutoff < 0.5), Kaiser window of parameter beta, unit DC gain.
std::vector<double> kaiserLowpass(int taps, double cutoff, double beta);

// Low-pass FIR for decimating by `factor`: passband to 0.42 of the output rate, at least
// 70 dB attenuation from the output Nyquist frequency up (Kaiser's design formulas).
std::vector<double> decimationFilter(int factor);

// y[n] = sum_k h[k] x[n factor + (taps-1)/2 - k] (zero outside x), n = 0 .. ceil(size/factor)-1.
std::vector<double> decimate(const std::vector<double>& x, int factor, const std::vector<double>& h);

// Windowed-sinc interpolation from fsIn to fsOut; the cutoff is the lower Nyquist frequency
// (a brick wall softened by a Kaiser window spanning `halfWidth` zero crossings either side).
std::vector<double> resample(const std::vector<double>& x, double fsIn, double fsOut, int halfWidth = 50);

}  // namespace orosim::acoustics
