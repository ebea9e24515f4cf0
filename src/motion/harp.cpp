#include "src/motion/harp.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Complex = std::complex<double>;

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Raised-cosine band edge: 1 inside (1 - rolloff), 0 beyond 1 (d = distance / radius).
double bandWeight(double d, double rolloff) {
  if (d >= 1.0) return 0.0;
  const double edge = 1.0 - rolloff;
  if (d <= edge || rolloff <= 0) return 1.0;
  return 0.5 * (1.0 + std::cos(kPi * (d - edge) / rolloff));
}

Eigen::Matrix<double, 3, 2> inPlane(const Eigen::Matrix4d& affine) { return affine.block<3, 2>(0, 0); }

bool sameGrid(const core::Image& a, const core::Image& b) {
  return a.dims == b.dims && (a.affine - b.affine).cwiseAbs().maxCoeff() < 1e-9;
}

void checkSlice(const core::Image& image, const std::string& what) {
  core::validateImage(image, what);
  if (image.dims[2] != 1 || image.ncomp != 1)
    throw InputError(what + ": expected a 2D scalar slice (nz = 1, one component; got nz = " +
                     std::to_string(image.dims[2]) + ", " + std::to_string(image.ncomp) + " components)");
  if (image.dims[0] < 4 || image.dims[1] < 4)
    throw InputError(what + ": expected at least 4 x 4 pixels (got " + std::to_string(image.dims[0]) + " x " +
                     std::to_string(image.dims[1]) + ")");
}

void validateOptions(const HarpOptions& o) {
  std::ostringstream s;
  if (!(o.bandRadius > 0 && o.bandRadius < 1)) s << "band radius " << o.bandRadius << " (expected (0, 1) of |w|); ";
  if (!(o.rolloff >= 0 && o.rolloff <= 1)) s << "rolloff " << o.rolloff << " (expected [0, 1]); ";
  if (!(o.phaseTolerance > 0)) s << "phase tolerance " << o.phaseTolerance << " (expected > 0 rad); ";
  if (o.maxIterations < 1) s << "max iterations " << o.maxIterations << " (expected >= 1); ";
  if (!(o.maxStep > 0 && o.maxStep < 1)) s << "max step " << o.maxStep << " (expected (0, 1) tag periods); ";
  if (!(o.minMagnitude >= 0 && o.minMagnitude < 1)) s << "min magnitude " << o.minMagnitude << " (expected [0, 1)); ";
  if (o.ringGuesses < 0) s << "ring guesses " << o.ringGuesses << " (expected >= 0); ";
  if (!s.str().empty()) throw InputError("HARP options: " + s.str().substr(0, s.str().size() - 2));
}

}  // namespace

HarmonicImage::HarmonicImage(const core::Image& tagged, const Eigen::Vector3d& waveVector, const HarpOptions& options)
    : width_(tagged.dims[0]), height_(tagged.dims[1]), affine_(tagged.affine) {
  checkSlice(tagged, "HARP: tagged image");
  frequency_ = inPlane(affine_).transpose() * waveVector;
  const double wn = frequency_.norm();
  if (!(wn > 0) || std::abs(frequency_.x()) >= kPi || std::abs(frequency_.y()) >= kPi) {
    std::ostringstream s;
    s << "HARP: tag frequency (" << frequency_.x() << ", " << frequency_.y()
      << ") rad/pixel must be non-zero and below the Nyquist limit pi (tag spacing above 2 pixels, tags in the plane)";
    throw InputError(s.str());
  }
  validateOptions(options);

  cv::Mat image(height_, width_, CV_64F);
  for (int j = 0; j < height_; ++j)
    for (int i = 0; i < width_; ++i) image.at<double>(j, i) = tagged.at(i, j, 0);
  cv::Mat spectrum;
  cv::dft(image, spectrum, cv::DFT_COMPLEX_OUTPUT);
  cv::Mat filtered(spectrum.size(), CV_64FC2), du(spectrum.size(), CV_64FC2), dv(spectrum.size(), CV_64FC2);
  const double radius = options.bandRadius * wn;
  for (int j = 0; j < height_; ++j) {
    const double wv = 2 * kPi * (j < (height_ + 1) / 2 ? j : j - height_) / height_;
    for (int i = 0; i < width_; ++i) {
      const double wu = 2 * kPi * (i < (width_ + 1) / 2 ? i : i - width_) / width_;
      const double h = bandWeight((Eigen::Vector2d(wu, wv) - frequency_).norm() / radius, options.rolloff);
      const cv::Vec2d f = spectrum.at<cv::Vec2d>(j, i);
      const Complex g = Complex(f[0], f[1]) * h;
      const Complex gu = Complex(0, wu) * g, gv = Complex(0, wv) * g;
      filtered.at<cv::Vec2d>(j, i) = cv::Vec2d(g.real(), g.imag());
      du.at<cv::Vec2d>(j, i) = cv::Vec2d(gu.real(), gu.imag());
      dv.at<cv::Vec2d>(j, i) = cv::Vec2d(gv.real(), gv.imag());
    }
  }
  cv::Mat c, cu, cv_;
  cv::dft(filtered, c, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT);
  cv::dft(du, cu, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT);
  cv::dft(dv, cv_, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT);
  const std::size_t n = std::size_t(width_) * height_;
  base_.resize(n);
  baseU_.resize(n);
  baseV_.resize(n);
  std::vector<double> magnitudes(n);
  for (int j = 0; j < height_; ++j) {
    for (int i = 0; i < width_; ++i) {
      const std::size_t k = std::size_t(j) * width_ + i;
      const Complex demod = std::polar(1.0, -(frequency_.x() * i + frequency_.y() * j));
      const cv::Vec2d a = c.at<cv::Vec2d>(j, i), au = cu.at<cv::Vec2d>(j, i), av = cv_.at<cv::Vec2d>(j, i);
      const Complex v(a[0], a[1]);
      base_[k] = v * demod;
      baseU_[k] = (Complex(au[0], au[1]) - Complex(0, frequency_.x()) * v) * demod;
      baseV_[k] = (Complex(av[0], av[1]) - Complex(0, frequency_.y()) * v) * demod;
      magnitudes[k] = std::abs(base_[k]);
    }
  }
  const std::size_t p95 = std::min(n - 1, std::size_t(0.95 * double(n)));
  std::nth_element(magnitudes.begin(), magnitudes.begin() + long(p95), magnitudes.end());
  threshold_ = options.minMagnitude * magnitudes[p95];
}

bool HarmonicImage::inside(const Eigen::Vector2d& p) const {
  return p.allFinite() && p.x() >= 0 && p.y() >= 0 && p.x() <= width_ - 1 && p.y() <= height_ - 1;
}

void HarmonicImage::sample(const Eigen::Vector2d& p, Complex& b, Complex& bu, Complex& bv) const {
  b = bu = bv = 0.0;
  if (!inside(p)) return;
  const int i0 = std::min(int(p.x()), width_ - 2), j0 = std::min(int(p.y()), height_ - 2);
  const double fx = p.x() - i0, fy = p.y() - j0;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  const std::size_t k[4] = {std::size_t(j0) * width_ + i0, std::size_t(j0) * width_ + i0 + 1,
                            std::size_t(j0 + 1) * width_ + i0, std::size_t(j0 + 1) * width_ + i0 + 1};
  for (int c = 0; c < 4; ++c) {
    b += w[c] * base_[k[c]];
    bu += w[c] * baseU_[k[c]];
    bv += w[c] * baseV_[k[c]];
  }
}

Complex HarmonicImage::value(const Eigen::Vector2d& p) const {
  Complex b, bu, bv;
  sample(p, b, bu, bv);
  return b * std::polar(1.0, frequency_.dot(p));
}

double HarmonicImage::phase(const Eigen::Vector2d& p) const { return std::arg(value(p)); }

double HarmonicImage::magnitude(const Eigen::Vector2d& p) const {
  Complex b, bu, bv;
  sample(p, b, bu, bv);
  return std::abs(b);
}

Eigen::Vector2d HarmonicImage::phaseGradient(const Eigen::Vector2d& p) const {
  Complex b, bu, bv;
  sample(p, b, bu, bv);
  const double m2 = std::norm(b);
  if (!(m2 > 0)) return frequency_;
  return frequency_ + Eigen::Vector2d((std::conj(b) * bu).imag(), (std::conj(b) * bv).imag()) / m2;
}

core::Image HarmonicImage::phaseImage() const {
  core::Image out;
  out.dims = {width_, height_, 1};
  out.affine = affine_;
  out.spacing = affine_.block<3, 3>(0, 0).colwise().norm().transpose();
  out.data.resize(out.numVoxels());
  out.description = "HARP wrapped phase (rad)";
  for (int j = 0; j < height_; ++j)
    for (int i = 0; i < width_; ++i) out.at(i, j, 0) = float(phase(Eigen::Vector2d(i, j)));
  return out;
}

core::Image HarmonicImage::magnitudeImage() const {
  core::Image out = phaseImage();
  out.description = "HARP harmonic magnitude";
  for (int j = 0; j < height_; ++j)
    for (int i = 0; i < width_; ++i) out.at(i, j, 0) = float(std::abs(base_[std::size_t(j) * width_ + i]));
  return out;
}

Eigen::Vector2d HarpFrame::phase(const Eigen::Vector2d& p) const { return {first.phase(p), second.phase(p)}; }

PhaseSolution HarpFrame::solve(const Eigen::Vector2d& target, const Eigen::Vector2d& guess,
                               const HarpOptions& options) const {
  PhaseSolution s;
  s.pixel = guess;
  const double period = 2 * kPi / std::max(first.frequency().norm(), second.frequency().norm());
  for (s.iterations = 0; s.iterations <= options.maxIterations; ++s.iterations) {
    if (!first.inside(s.pixel)) return s;
    const Eigen::Vector2d r(wrap(first.phase(s.pixel) - target.x()), wrap(second.phase(s.pixel) - target.y()));
    if (r.cwiseAbs().maxCoeff() < options.phaseTolerance) {
      s.converged = first.magnitude(s.pixel) >= first.tissueThreshold() &&
                    second.magnitude(s.pixel) >= second.tissueThreshold();
      return s;
    }
    Eigen::Matrix2d j;
    j.row(0) = first.phaseGradient(s.pixel).transpose();
    j.row(1) = second.phaseGradient(s.pixel).transpose();
    if (!(std::abs(j.determinant()) > 1e-3 * first.frequency().norm() * second.frequency().norm())) return s;
    Eigen::Vector2d step = -j.inverse() * r;
    // A step longer than a quarter tag period left the linear range of the phase.
    if (step.norm() > 0.25 * period) step *= 0.25 * period / step.norm();
    s.pixel += step;
  }
  return s;
}

HarpSlice::HarpSlice(const std::vector<core::Image>& first, const std::vector<core::Image>& second,
                     const TagSpec& firstTags, const TagSpec& secondTags, const HarpOptions& options)
    : options_(options) {
  if (first.empty() || first.size() != second.size())
    throw InputError("HARP slice: expected the same number (>= 1) of frames for both tag directions (got " +
                     std::to_string(first.size()) + " and " + std::to_string(second.size()) + ")");
  for (std::size_t t = 0; t < first.size(); ++t) {
    for (const core::Image* image : {&first[t], &second[t]}) {
      if (!sameGrid(*image, first[0]))
        throw InputError("HARP slice: frame " + std::to_string(t) + " (" +
                         (image == &first[t] ? "first" : "second") +
                         " tag direction) is not on the pixel grid of frame 0 (dims and affine must agree)");
    }
    frames_.push_back(HarpFrame{HarmonicImage(first[t], firstTags.waveVector(), options),
                                HarmonicImage(second[t], secondTags.waveVector(), options)});
  }
  affine_ = first[0].affine;
  const Eigen::Vector2d w1 = frames_[0].first.frequency(), w2 = frames_[0].second.frequency();
  if (std::abs(w1.x() * w2.y() - w1.y() * w2.x()) < 0.1 * w1.norm() * w2.norm())
    throw InputError("HARP slice: the two tag directions must be independent in the slice plane");
  periodPixels_ = 2 * kPi / std::max(w1.norm(), w2.norm());
}

Eigen::Vector2d HarpSlice::pixelOf(const Eigen::Vector3d& world) const {
  const Eigen::Matrix<double, 3, 2> a = inPlane(affine_);
  return (a.transpose() * a).inverse() * a.transpose() * (world - affine_.block<3, 1>(0, 3));
}

Eigen::Vector3d HarpSlice::worldOf(const Eigen::Vector2d& p) const {
  return inPlane(affine_) * p + affine_.block<3, 1>(0, 3);
}

PhaseSolution HarpSlice::refine(const HarpFrame& frame, const Eigen::Vector2d& target, const Eigen::Vector2d& previous,
                                const Eigen::Vector2d& predicted, const std::vector<Eigen::Vector2d>& extra,
                                int& restarts) const {
  const Eigen::Vector2d centre = options_.predict ? predicted : previous;
  const double limit = options_.maxStep * periodPixels_;
  auto accepted = [&](const PhaseSolution& s) { return s.converged && (s.pixel - centre).norm() <= limit; };
  PhaseSolution s = frame.solve(target, centre, options_);
  if (accepted(s)) return s;
  ++restarts;
  std::vector<Eigen::Vector2d> guesses{previous, predicted};
  guesses.insert(guesses.end(), extra.begin(), extra.end());
  for (int r = 0; r < options_.ringGuesses; ++r) {
    const double a = 2 * kPi * r / options_.ringGuesses;
    guesses.push_back(centre + 0.25 * periodPixels_ * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  PhaseSolution best;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& g : guesses) {
    const PhaseSolution c = frame.solve(target, g, options_);
    if (accepted(c) && (c.pixel - centre).norm() < bestDistance) {
      best = c;
      bestDistance = (c.pixel - centre).norm();
    }
  }
  return best;
}

HarpTrack HarpSlice::track(const Eigen::Vector3d& world) const {
  HarpTrack out;
  std::vector<Eigen::Vector2d> p{pixelOf(world)};
  const HarpFrame& f0 = frames_[0];
  const bool tissue = f0.first.inside(p[0]) && f0.first.magnitude(p[0]) >= f0.first.tissueThreshold() &&
                      f0.second.magnitude(p[0]) >= f0.second.tissueThreshold();
  out.positions.push_back(worldOf(p[0]));
  out.tracked.push_back(tissue);
  const Eigen::Vector2d target = f0.phase(p[0]);
  bool lost = !tissue;
  for (int t = 1; t < numFrames(); ++t) {
    if (!lost) {
      const Eigen::Vector2d predicted = t >= 2 ? Eigen::Vector2d(2 * p[t - 1] - p[t - 2]) : p[t - 1];
      const PhaseSolution s = refine(frames_[t], target, p[t - 1], predicted, {}, out.restarts);
      lost = !s.converged;
      p.push_back(lost ? p[t - 1] : s.pixel);
    } else {
      p.push_back(p[t - 1]);
    }
    out.positions.push_back(worldOf(p[t]));
    out.tracked.push_back(!lost);
  }
  return out;
}

namespace {
// Restart guesses for pixel (i, j) from the neighbours already solved in raster order (left,
// up, up-left, up-right): each neighbour's solution shifted back by its offset.
std::vector<Eigen::Vector2d> solvedNeighbours(int i, int j, int w, const std::vector<char>& solved,
                                              const std::vector<Eigen::Vector2d>& solution) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& d : {Eigen::Vector2i(-1, 0), Eigen::Vector2i(0, -1), Eigen::Vector2i(-1, -1), Eigen::Vector2i(1, -1)}) {
    const int ni = i + d.x(), nj = j + d.y();
    if (ni < 0 || nj < 0 || ni >= w) continue;
    const std::size_t nid = std::size_t(nj) * w + ni;
    if (solved[nid]) out.push_back(solution[nid] - d.cast<double>());
  }
  return out;
}
}  // namespace

void HarpSlice::checkFrame(int t) const {
  if (t < 0 || t >= numFrames())
    throw InputError("HARP dense reference: frame " + std::to_string(t) + " out of range 0.." + std::to_string(numFrames() - 1));
}

bool HarpSlice::tissue(const HarpFrame& f, const Eigen::Vector2d& x) const {
  return f.first.magnitude(x) >= f.first.tissueThreshold() && f.second.magnitude(x) >= f.second.tissueThreshold();
}

DenseReference HarpSlice::emptyReference() const {
  const int w = frames_[0].first.width(), h = frames_[0].first.height();
  DenseReference out;
  for (core::Image* image : {&out.reference, &out.displacement, &out.tracked}) {
    image->dims = {w, h, 1};
    image->affine = affine_;
    image->spacing = affine_.block<3, 3>(0, 0).colwise().norm().transpose();
    image->ncomp = image == &out.tracked ? 1 : 3;
    image->data.assign(image->numVoxels() * std::size_t(image->ncomp), 0.0f);
  }
  out.reference.description = "HARP reference position at TF1 (mm)";
  out.displacement.description = "HARP in-plane displacement x - X (mm)";
  out.tracked.description = "HARP tracked pixels";
  return out;
}

void HarpSlice::setReference(DenseReference& out, int i, int j, const Eigen::Vector2d& referencePixel) const {
  const Eigen::Vector3d reference = worldOf(referencePixel), displacement = worldOf(Eigen::Vector2d(i, j)) - reference;
  for (int c = 0; c < 3; ++c) {
    out.reference.at(i, j, 0, c) = float(reference[c]);
    out.displacement.at(i, j, 0, c) = float(displacement[c]);
  }
  out.tracked.at(i, j, 0) = 1.0f;
}

DenseReference HarpSlice::denseReference(int t) const {
  checkFrame(t);
  const HarpFrame& ft = frames_[std::size_t(t)];
  const int w = ft.first.width(), h = ft.first.height();
  DenseReference out = emptyReference();
  // y[k][pixel]: where the material at the pixel in frame t was in frame k.
  std::vector<std::vector<Eigen::Vector2d>> y(std::size_t(t) + 1, std::vector<Eigen::Vector2d>(std::size_t(w) * h));
  std::vector<char> ok(std::size_t(w) * h, 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t id = std::size_t(j) * w + i;
      const Eigen::Vector2d x(i, j);
      if (!tissue(ft, x)) continue;
      const Eigen::Vector2d target = ft.phase(x);
      y[std::size_t(t)][id] = x;
      bool good = true;
      for (int k = t - 1; k >= 0 && good; --k) {
        const Eigen::Vector2d previous = y[std::size_t(k) + 1][id];
        const Eigen::Vector2d predicted =
            k + 2 <= t ? Eigen::Vector2d(2 * previous - y[std::size_t(k) + 2][id]) : previous;
        const PhaseSolution s = refine(frames_[std::size_t(k)], target, previous, predicted,
                                       solvedNeighbours(i, j, w, ok, y[std::size_t(k)]), out.restarts);
        good = s.converged;
        y[std::size_t(k)][id] = s.pixel;
      }
      if (!good) continue;
      ok[id] = 1;
      setReference(out, i, j, y[0][id]);
    }
  }
  return out;
}

std::vector<DenseReference> HarpSlice::denseReferences(const std::vector<int>& frames) const {
  int last = 0;
  for (int t : frames) {
    checkFrame(t);
    last = std::max(last, t);
  }
  const int w = frames_[0].first.width(), h = frames_[0].first.height();
  const std::size_t n = std::size_t(w) * h;
  // Per pixel of the current frame: its TF1 position (pixels), where its material was one
  // frame earlier, and whether it is tracked.
  std::vector<Eigen::Vector2d> ref(n), back(n), newRef(n), newBack(n), back2(n);
  std::vector<char> ok(n, 0), newOk(n, 0), ok2(n, 0);
  const bool accel = options_.sweepAcceleration;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Eigen::Vector2d x(i, j);
      const std::size_t id = std::size_t(j) * w + i;
      if (!tissue(frames_[0], x)) continue;
      ref[id] = back[id] = x;
      ok[id] = 1;
    }
  std::vector<DenseReference> out(frames.size());
  int restarts = 0;
  const auto emit = [&](int t) {
    for (std::size_t k = 0; k < frames.size(); ++k) {
      if (frames[k] != t) continue;
      out[k] = emptyReference();
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
          if (ok[std::size_t(j) * w + i]) setReference(out[k], i, j, ref[std::size_t(j) * w + i]);
      out[k].restarts = restarts;
    }
  };
  emit(0);
  // TF1 position of the material at pixel y of the previous frame: bilinear in its map where
  // the four pixels around y are tracked, else from the nearest tracked one of them.
  const auto referenceAt = [&](const Eigen::Vector2d& y, Eigen::Vector2d& X) {
    const int i0 = int(std::floor(y.x())), j0 = int(std::floor(y.y()));
    const double fx = y.x() - i0, fy = y.y() - j0;
    double wsum = 0, best = 1e300;
    Eigen::Vector2d acc = Eigen::Vector2d::Zero(), nearest = Eigen::Vector2d::Zero();
    bool all = true;
    for (int dj = 0; dj <= 1; ++dj)
      for (int di = 0; di <= 1; ++di) {
        const int i = i0 + di, j = j0 + dj;
        const bool in = i >= 0 && j >= 0 && i < w && j < h && ok[std::size_t(j) * w + i];
        if (!in) {
          all = false;
          continue;
        }
        const Eigen::Vector2d r = ref[std::size_t(j) * w + i];
        const double wt = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
        acc += wt * r;
        wsum += wt;
        const double d2 = (y - Eigen::Vector2d(i, j)).squaredNorm();
        if (d2 < best) best = d2, nearest = r + (y - Eigen::Vector2d(i, j));
      }
    if (best == 1e300) return false;
    X = all ? Eigen::Vector2d(acc / wsum) : nearest;
    return true;
  };
  const double period = periodPixels_;
  for (int t = 1; t <= last; ++t) {
    const HarpFrame& ft = frames_[std::size_t(t)];
    const HarpFrame& fp = frames_[std::size_t(t) - 1];
    std::fill(newOk.begin(), newOk.end(), 0);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const std::size_t id = std::size_t(j) * w + i;
        const Eigen::Vector2d x(i, j);
        if (!tissue(ft, x)) continue;
        // The motion of the material at x over the previous frame, or its tracked neighbours' mean.
        Eigen::Vector2d v = Eigen::Vector2d::Zero();
        if (ok[id]) {
          v = x - back[id];
          if (accel && ok2[id]) v = 2 * v - (x - back2[id]);
        } else {
          int cnt = 0;
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int ni = i + di, nj = j + dj;
              if (ni < 0 || nj < 0 || ni >= w || nj >= h || !ok[std::size_t(nj) * w + ni]) continue;
              v += Eigen::Vector2d(ni, nj) - back[std::size_t(nj) * w + ni];
              ++cnt;
            }
          if (cnt) v /= cnt;
        }
        const Eigen::Vector2d target = ft.phase(x);
        const PhaseSolution s = refine(fp, target, x, x - v, solvedNeighbours(i, j, w, newOk, newBack), restarts);
        if (!s.converged) continue;
        Eigen::Vector2d X;
        if (!referenceAt(s.pixel, X)) continue;
        if (t > 1) {
          const PhaseSolution s0 = frames_[0].solve(target, X, options_);
          if (!s0.converged || (s0.pixel - X).norm() > 0.25 * period) continue;
          X = s0.pixel;
        }
        newRef[id] = X;
        newBack[id] = s.pixel;
        newOk[id] = 1;
      }
    // Tag jumps: a displacement half a period or more away from its neighbours' median.
    std::vector<char> keep = newOk;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const std::size_t id = std::size_t(j) * w + i;
        if (!newOk[id]) continue;
        std::vector<double> dx, dy;
        for (int dj = -2; dj <= 2; ++dj)
          for (int di = -2; di <= 2; ++di) {
            const int ni = i + di, nj = j + dj;
            if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
            const std::size_t nid = std::size_t(nj) * w + ni;
            if (!newOk[nid]) continue;
            const Eigen::Vector2d d = Eigen::Vector2d(ni, nj) - newRef[nid];
            dx.push_back(d.x());
            dy.push_back(d.y());
          }
        if (dx.size() < 4) continue;
        const auto median = [](std::vector<double>& a) {
          std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
          return a[a.size() / 2];
        };
        const Eigen::Vector2d m(median(dx), median(dy));
        if ((Eigen::Vector2d(i, j) - newRef[id] - m).norm() > 0.5 * period) keep[id] = 0;
      }
    // Frame t becomes the previous frame, frame t-1 the one before it (the buffers left
    // behind are overwritten where they are next marked tracked).
    ok2.swap(ok);
    ok.swap(keep);
    back2.swap(back);
    back.swap(newBack);
    ref.swap(newRef);
    emit(t);
  }
  return out;
}

}  // namespace orosim::motion
