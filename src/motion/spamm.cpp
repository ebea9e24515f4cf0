#include "src/motion/spamm.h"

#include <Eigen/Geometry>
#include <cmath>
#include <complex>
#include <opencv2/core.hpp>
#include <random>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void validate(const SliceGeometry& slice, const SpammOptions& o) {
  const std::string what = "SPAMM slice: ";
  if (slice.width < 2 || slice.height < 2)
    throw InputError(what + "width and height must be at least 2 pixels (got " + std::to_string(slice.width) +
                     " x " + std::to_string(slice.height) + ")");
  if (!(slice.pixelSpacing > 0) || !(slice.thickness > 0))
    throw InputError(what + "pixel spacing and thickness must be > 0 mm (got " + num(slice.pixelSpacing) + ", " +
                     num(slice.thickness) + ")");
  if (o.tags.empty()) throw InputError(what + "no tag direction (expected one or two TagSpecs)");
  for (std::size_t t = 0; t < o.tags.size(); ++t) {
    if (!(o.tags[t].spacing > 0))
      throw InputError(what + "tag " + std::to_string(t) + ": spacing must be > 0 mm (got " + num(o.tags[t].spacing) + ")");
    if (!(o.tags[t].direction.norm() > 0) || !o.tags[t].direction.allFinite())
      throw InputError(what + "tag " + std::to_string(t) + ": direction must be a finite non-zero vector");
  }
  if (o.flipAngles.empty()) throw InputError(what + "no tagging pulses (expected flip angles, e.g. 45 45)");
  if (!(o.t1 > 0)) throw InputError(what + "T1 must be > 0 s (got " + num(o.t1) + ")");
  if (!(o.time >= 0)) throw InputError(what + "time after tagging must be >= 0 s (got " + num(o.time) + ")");
  if (!(o.noiseSigma >= 0)) throw InputError(what + "noise sigma must be >= 0 (got " + num(o.noiseSigma) + ")");
  if (o.oversampling < 1 || o.oversampling > 16)
    throw InputError(what + "oversampling must be 1..16 (got " + std::to_string(o.oversampling) + ")");
  if (o.throughPlaneSamples < 1)
    throw InputError(what + "through-plane samples must be >= 1 (got " + std::to_string(o.throughPlaneSamples) + ")");
}

// Keeps the central w x h coefficients of the spectrum of `fine` (s w x s h), i.e. the
// samples a scanner with this field of view and resolution records; returns the real
// image they reconstruct at the coarse pixel centres.
cv::Mat truncateKSpace(const cv::Mat& fine, int w, int h, int s) {
  cv::Mat spectrum;
  cv::dft(fine, spectrum, cv::DFT_COMPLEX_OUTPUT);
  cv::Mat coarse(h, w, CV_64FC2);
  const double scale = 1.0 / (double(s) * s);
  for (int j = 0; j < h; ++j) {
    const int kv = j < (h + 1) / 2 ? j : j - h;
    const int fj = (kv + fine.rows) % fine.rows;
    for (int i = 0; i < w; ++i) {
      const int ku = i < (w + 1) / 2 ? i : i - w;
      const int fi = (ku + fine.cols) % fine.cols;
      coarse.at<cv::Vec2d>(j, i) = spectrum.at<cv::Vec2d>(fj, fi) * scale;
    }
  }
  cv::Mat image;
  cv::dft(coarse, image, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT);
  cv::Mat planes[2];
  cv::split(image, planes);
  return planes[0];
}

}  // namespace

const char* orientationName(SliceOrientation orientation) {
  switch (orientation) {
    case SliceOrientation::Sagittal: return "sagittal";
    case SliceOrientation::Coronal: return "coronal";
    case SliceOrientation::Axial: return "axial";
  }
  return "?";
}

Eigen::Matrix3d sliceAxes(SliceOrientation orientation) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d a;
  switch (orientation) {
    case SliceOrientation::Sagittal: a << x, z, y; break;
    case SliceOrientation::Coronal: a << y, z, x; break;
    case SliceOrientation::Axial: a << x, y, z; break;
  }
  return a;
}

Eigen::Matrix4d sliceAffine(const SliceGeometry& slice) {
  const Eigen::Matrix3d a = sliceAxes(slice.orientation);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = a.col(0) * slice.pixelSpacing;
  m.block<3, 1>(0, 1) = a.col(1) * slice.pixelSpacing;
  m.block<3, 1>(0, 2) = a.col(2) * slice.thickness;
  m.block<3, 1>(0, 3) = a.col(0) * slice.origin.x() + a.col(1) * slice.origin.y() + a.col(2) * slice.position;
  return m;
}

ReferenceMap referenceMapFromDisplacement(std::function<Eigen::Vector3d(const Eigen::Vector3d&)> u) {
  return [u = std::move(u)](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - u(x); };
}

ScalarField scalarFieldFromImage(const core::Image& image) {
  core::validateImage(image, "tissue image");
  if (image.ncomp != 1)
    throw InputError("tissue image: expected a scalar image (got " + std::to_string(image.ncomp) + " components)");
  const Eigen::Matrix4d inverse = image.affine.inverse();
  return [image, inverse](const Eigen::Vector3d& x) -> double {
    const Eigen::Vector3d p = (inverse * x.homogeneous()).head<3>();
    const int i0 = int(std::floor(p.x())), j0 = int(std::floor(p.y())), k0 = int(std::floor(p.z()));
    const double fx = p.x() - i0, fy = p.y() - j0, fz = p.z() - k0;
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
      const int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
      // A flat image (nz = 1) is its own neighbour through the plane.
      const int kk = image.dims[2] == 1 ? 0 : k;
      if (i < 0 || j < 0 || kk < 0 || i >= image.dims[0] || j >= image.dims[1] || kk >= image.dims[2]) continue;
      if (image.dims[2] == 1 && std::abs(p.z()) > 0.5) continue;
      const double w = ((c & 1) ? fx : 1 - fx) * (((c >> 1) & 1) ? fy : 1 - fy) * (((c >> 2) & 1) ? fz : 1 - fz);
      v += w * image.at(i, j, kk);
    }
    return v;
  };
}

Eigen::Vector3d TagSpec::waveVector() const { return direction.normalized() * (2.0 * kPi / spacing); }

std::vector<double> spamm11Flips() { return {45.0, 45.0}; }
std::vector<double> spamm121Flips() { return {22.5, 45.0, 22.5}; }

double spammModulation(const std::vector<double>& flipDegrees, double phi) {
  Eigen::Vector3d m = Eigen::Vector3d::UnitZ();
  for (std::size_t p = 0; p < flipDegrees.size(); ++p) {
    if (p > 0) m = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) * m;
    m = Eigen::AngleAxisd(flipDegrees[p] * kPi / 180.0, Eigen::Vector3d::UnitX()) * m;
  }
  return m.z();
}

core::Image spammSlice(const SliceGeometry& slice, const ReferenceMap& reference, const SpammOptions& options) {
  validate(slice, options);
  if (!reference) throw InputError("SPAMM slice: no reference map (expected a callable current -> TF1 position)");
  const Eigen::Matrix3d axes = sliceAxes(slice.orientation);
  const int s = options.oversampling;
  const int fw = slice.width * s, fh = slice.height * s;
  const double step = slice.pixelSpacing / s;
  const double fade = std::exp(-options.time / options.t1);
  std::vector<Eigen::Vector3d> k;
  for (const TagSpec& t : options.tags) k.push_back(t.waveVector());

  cv::Mat fine(fh, fw, CV_64F);
  const int nt = options.throughPlaneSamples;
  for (int j = 0; j < fh; ++j) {
    for (int i = 0; i < fw; ++i) {
      double sum = 0.0;
      for (int t = 0; t < nt; ++t) {
        const double w = ((t + 0.5) / nt - 0.5) * slice.thickness;
        const Eigen::Vector3d x = axes.col(0) * (slice.origin.x() + i * step) +
                                  axes.col(1) * (slice.origin.y() + j * step) + axes.col(2) * (slice.position + w);
        const Eigen::Vector3d X = reference(x);
        double m = 1.0;
        for (std::size_t d = 0; d < k.size(); ++d)
          m *= spammModulation(options.flipAngles, k[d].dot(X) + options.tags[d].phaseOffset);
        const double rho = options.tissue ? options.tissue(options.tissueAtReference ? X : x) : 1.0;
        sum += rho * (m * fade + 1.0 - fade);
      }
      fine.at<double>(j, i) = sum / nt;
    }
  }
  const cv::Mat signal = s > 1 ? truncateKSpace(fine, slice.width, slice.height, s) : fine;

  core::Image image;
  image.dims = {slice.width, slice.height, 1};
  image.spacing = Eigen::Vector3d(slice.pixelSpacing, slice.pixelSpacing, slice.thickness);
  image.affine = sliceAffine(slice);
  image.data.resize(image.numVoxels());
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.noiseSigma > 0 ? options.noiseSigma : 1.0);
  for (int j = 0; j < slice.height; ++j) {
    for (int i = 0; i < slice.width; ++i) {
      double re = signal.at<double>(j, i), im = 0.0;
      if (options.noiseSigma > 0) {
        re += noise(rng);
        im += noise(rng);
      }
      image.at(i, j, 0) = float(std::hypot(re, im));
    }
  }
  std::ostringstream d;
  d << "SPAMM " << orientationName(slice.orientation) << " t=" << options.time << "s";
  image.description = d.str();
  return image;
}

}  // namespace orosim::motion
