#include "src/motion/displacement_field.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

namespace {
constexpr double kSlack = 1e-9;  // voxel units

std::string fmt(const Vec3& x) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << x.x() << " " << x.y() << " " << x.z() << ")";
  return s.str();
}
}  // namespace

DisplacementField::DisplacementField(core::Image image, std::string name, OutsidePolicy outside)
    : image_(std::move(image)), name_(std::move(name)), outside_(outside) {
  core::validateImage(image_, name_);
  if (image_.ncomp != 3)
    throw InputError(name_ + ": a displacement field needs 3 components per voxel, the image has " +
                     std::to_string(image_.ncomp));
  for (int a = 0; a < 3; ++a)
    if (image_.dims[a] < 2)
      throw InputError(name_ + ": dimension " + std::to_string(a) + " is " + std::to_string(image_.dims[a]) +
                       "; a displacement field needs at least 2 voxels on every axis");
  A_ = image_.affine.topLeftCorner<3, 3>();
  origin_ = image_.affine.topRightCorner<3, 1>();
  const double det = A_.determinant();
  if (!std::isfinite(det) || !origin_.allFinite() || std::abs(det) < 1e-12 * std::pow(A_.norm(), 3))
    throw InputError(name_ + ": the voxel->world affine is singular or not finite");
  Ainv_ = A_.inverse();
  minSpacing_ = A_.colwise().norm().minCoeff();
}

DisplacementField DisplacementField::zeros(const Index3& dims, const Eigen::Matrix4d& affine, std::string name) {
  core::Image img;
  img.dims = dims;
  img.ncomp = 3;
  img.affine = affine;
  img.spacing = affine.topLeftCorner<3, 3>().colwise().norm().transpose();
  img.intentCode = 1007;
  img.data.assign(img.numVoxels() * 3, 0.f);
  return DisplacementField(std::move(img), std::move(name));
}

DisplacementField DisplacementField::fromFunction(const Index3& dims, const Eigen::Matrix4d& affine, std::string name,
                                                  const std::function<Vec3(const Vec3&)>& u) {
  DisplacementField f = zeros(dims, affine, std::move(name));
  forEachVoxel(dims, [&](int i, int j, int k) { f.setVoxel(i, j, k, u(f.worldOf(i, j, k))); });
  return f;
}

DisplacementField DisplacementField::read(const std::string& path, OutsidePolicy outside) {
  core::Image img = core::readNifti(path);
  double s = 1;
  if (img.unit == "m")
    s = 1e3;
  else if (img.unit == "um")
    s = 1e-3;
  if (s != 1)
    for (float& v : img.data) v = static_cast<float>(v * s);
  img.unit = "mm";
  return DisplacementField(std::move(img), path, outside);
}

void DisplacementField::write(const std::string& path) const {
  core::Image img = image_;
  img.intentCode = 1007;
  img.unit = "mm";
  core::writeNifti(path, img);
}

Vec3 DisplacementField::worldOf(int i, int j, int k) const { return A_ * Vec3(i, j, k) + origin_; }
Vec3 DisplacementField::indexOf(const Vec3& x) const { return Ainv_ * (x - origin_); }

bool DisplacementField::contains(const Vec3& x) const {
  const Vec3 q = indexOf(x);
  for (int a = 0; a < 3; ++a)
    if (!(q[a] >= -kSlack && q[a] <= image_.dims[a] - 1 + kSlack)) return false;
  return true;
}

Vec3 DisplacementField::voxel(int i, int j, int k) const {
  return {image_.at(i, j, k, 0), image_.at(i, j, k, 1), image_.at(i, j, k, 2)};
}

void DisplacementField::setVoxel(int i, int j, int k, const Vec3& u) {
  for (int c = 0; c < 3; ++c) image_.at(i, j, k, c) = static_cast<float>(u[c]);
}

DisplacementField::CellPosition DisplacementField::locate(const Vec3& x) const {
  CellPosition c;
  int* i0 = c.i0;
  double* f = c.f;
  bool* clamped = c.clamped;
  const Vec3 q = indexOf(x);
  for (int a = 0; a < 3; ++a) {
    const int n = image_.dims[a];
    double qa = q[a];
    clamped[a] = false;
    if (!(qa >= -kSlack && qa <= n - 1 + kSlack)) {
      if (outside_ == OutsidePolicy::Throw || !std::isfinite(qa))
        throw InputError(name_ + ": point " + fmt(x) + " mm is outside the grid (voxel index " + fmt(q) +
                         ", valid 0.." + std::to_string(image_.dims[0] - 1) + " x 0.." +
                         std::to_string(image_.dims[1] - 1) + " x 0.." + std::to_string(image_.dims[2] - 1) + ")");
      clamped[a] = true;
    }
    qa = std::clamp(qa, 0.0, double(n - 1));
    i0[a] = std::min(int(std::floor(qa)), n - 2);
    f[a] = qa - i0[a];
  }
  return c;
}

bool DisplacementField::sampleInRoi(const Vec3& x, const core::Image& roi, Vec3* u) const {
  if (!contains(x)) return false;
  const CellPosition c = locate(x);
  const int* i0 = c.i0;
  const double* f = c.f;
  double W = 0;
  Vec3 sum = Vec3::Zero();
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
        if (w <= 1e-12 || !inRoi(&roi, i0[0] + di, i0[1] + dj, i0[2] + dk)) continue;
        W += w;
        sum += w * voxel(i0[0] + di, i0[1] + dj, i0[2] + dk);
      }
  if (!(W > 0)) return false;
  *u = sum / W;
  return true;
}

Vec3 DisplacementField::sample(const Vec3& x, Mat3* gradient) const {
  const CellPosition cell = locate(x);
  const int* i0 = cell.i0;
  const double* f = cell.f;
  const bool* clamped = cell.clamped;
  Vec3 u = Vec3::Zero();
  Mat3 dq = Mat3::Zero();  // d u / d index
  for (int c = 0; c < 3; ++c) {
    double v[2][2][2];
    for (int dk = 0; dk < 2; ++dk)
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) v[dk][dj][di] = image_.at(i0[0] + di, i0[1] + dj, i0[2] + dk, c);
    // Interpolate along x, then y, then z, keeping the partial derivatives.
    double vx[2][2], dx[2][2];
    for (int dk = 0; dk < 2; ++dk)
      for (int dj = 0; dj < 2; ++dj) {
        vx[dk][dj] = v[dk][dj][0] + f[0] * (v[dk][dj][1] - v[dk][dj][0]);
        dx[dk][dj] = v[dk][dj][1] - v[dk][dj][0];
      }
    double vy[2], dxy[2], dy[2];
    for (int dk = 0; dk < 2; ++dk) {
      vy[dk] = vx[dk][0] + f[1] * (vx[dk][1] - vx[dk][0]);
      dxy[dk] = dx[dk][0] + f[1] * (dx[dk][1] - dx[dk][0]);
      dy[dk] = vx[dk][1] - vx[dk][0];
    }
    u[c] = vy[0] + f[2] * (vy[1] - vy[0]);
    dq(c, 0) = dxy[0] + f[2] * (dxy[1] - dxy[0]);
    dq(c, 1) = dy[0] + f[2] * (dy[1] - dy[0]);
    dq(c, 2) = vy[1] - vy[0];
  }
  if (gradient) {
    for (int a = 0; a < 3; ++a)
      if (clamped[a]) dq.col(a).setZero();
    *gradient = dq * Ainv_;
  }
  return u;
}

Mat3 DisplacementField::voxelGradient(int i, int j, int k) const {
  Mat3 dq;
  const int idx[3] = {i, j, k};
  for (int a = 0; a < 3; ++a) {
    int lo[3] = {i, j, k}, hi[3] = {i, j, k};
    if (idx[a] > 0) --lo[a];
    if (idx[a] < image_.dims[a] - 1) ++hi[a];
    dq.col(a) = (voxel(hi[0], hi[1], hi[2]) - voxel(lo[0], lo[1], lo[2])) / double(hi[a] - lo[a]);
  }
  return dq * Ainv_;
}

double DisplacementField::jacobianDeterminant(int i, int j, int k) const {
  return (Mat3::Identity() + voxelGradient(i, j, k)).determinant();
}

core::Image DisplacementField::jacobianDeterminantImage() const {
  core::Image out;
  out.dims = image_.dims;
  out.ncomp = 1;
  out.affine = image_.affine;
  out.spacing = image_.spacing;
  out.description = "det(I + grad u) of " + name_;
  out.data.resize(numVoxels());
  forEachVoxel(dims(), [&](int i, int j, int k) { out.at(i, j, k) = float(jacobianDeterminant(i, j, k)); });
  return out;
}

double DisplacementField::maxGradientNorm() const {
  double m = 0;
  forEachVoxel(dims(), [&](int i, int j, int k) {
    m = std::max(m, Eigen::JacobiSVD<Mat3>(voxelGradient(i, j, k)).singularValues()[0]);
  });
  return m;
}

bool DisplacementField::inRoi(const core::Image* roi, int i, int j, int k) const {
  if (!roi) return true;
  if (roi->dims != image_.dims || roi->data.size() < numVoxels())
    throw InputError(name_ + ": the region-of-interest mask is not on the field's grid (" +
                     std::to_string(roi->dims[0]) + "x" + std::to_string(roi->dims[1]) + "x" +
                     std::to_string(roi->dims[2]) + " voxels, expected " + std::to_string(image_.dims[0]) + "x" +
                     std::to_string(image_.dims[1]) + "x" + std::to_string(image_.dims[2]) + ")");
  return roi->at(i, j, k) != 0;
}

std::string DisplacementField::describeVoxel(int i, int j, int k) const {
  return "voxel (" + std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(k) + ") at " +
         fmt(worldOf(i, j, k)) + " mm";
}

double DisplacementField::requireNoFolding(const core::Image* roi) const {
  std::size_t folded = 0;
  double worst = INFINITY;
  Index3 at{0, 0, 0};
  forEachVoxel(dims(), [&](int i, int j, int k) {
    if (!inRoi(roi, i, j, k)) return;
    const double J = jacobianDeterminant(i, j, k);
    if (J < worst) {
      worst = J;
      at = {i, j, k};
    }
    if (!(J > 0)) ++folded;
  });
  if (folded == 0) return worst;
  std::ostringstream s;
  s << name_ << ": the map x -> x + u(x) folds (Jacobian determinant " << worst << " <= 0) at "
    << describeVoxel(at[0], at[1], at[2]) << "; " << folded << " voxel" << (folded > 1 ? "s" : "")
    << (roi ? " in the region of interest" : "") << " fold; expected det(I + grad u) > 0 for an invertible field";
  throw InputError(s.str());
}

}  // namespace orosim::motion
