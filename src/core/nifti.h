// NIfTI-1 single-file images (.nii, and .nii.gz through zlib). Read: datatypes uint8, int8,
// int16, uint16, int32, uint32, float32, float64, either byte order; scalar 3D images
// (dim[0] <= 3, or 4 with dim[4] = 1) and vector images (dim[0] = 5, dim[4] = 1, dim[5] =
// ncomp, normally intent_code 1007 VECTOR); scl_slope/scl_inter applied when slope != 0.
// Write: float32 or int16, qform and sform both set. Geometry is always reported in mm:
// spacing and the voxel->world affine are converted from the file's xyzt_units (m, mm, um;
// "unknown" is taken as mm) and `unit` says what the file declared. The affine is the
// sform when sform_code > 0, else the qform when qform_code > 0, else diag(pixdim).
// Errors name the file and the header field or byte offset.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace orosim::core {

struct Image {
  std::array<int, 3> dims{0, 0, 0};  // nx ny nz
  int ncomp = 1;                      // components per voxel
  Eigen::Vector3d spacing = Eigen::Vector3d::Ones();     // mm
  Eigen::Matrix4d affine = Eigen::Matrix4d::Identity();  // voxel index (i j k 1) -> world mm
  // Voxel values after scaling; NIfTI order: x fastest, then y, z, then component:
  // data[((c * nz + k) * ny + j) * nx + i].
  std::vector<float> data;
  std::string unit = "mm";  // spatial unit the file declared: "mm", "m", "um" or "" (unknown)
  int intentCode = 0;
  std::string description;

  std::size_t numVoxels() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
  std::size_t index(int i, int j, int k, int c = 0) const {
    return ((std::size_t(c) * dims[2] + k) * dims[1] + j) * dims[0] + i;
  }
  float at(int i, int j, int k, int c = 0) const { return data[index(i, j, k, c)]; }
  float& at(int i, int j, int k, int c = 0) { return data[index(i, j, k, c)]; }
  // World position (mm) of voxel centre (i, j, k).
  Eigen::Vector3d worldOf(double i, double j, double k) const {
    return (affine * Eigen::Vector4d(i, j, k, 1)).head<3>();
  }
};

enum class NiftiDatatype { Float32, Int16 };

// From bytes (plain or gzip-compressed, detected by the gzip magic); `name` for messages.
Image parseNifti(const std::string& bytes, const std::string& name);
Image readNifti(const std::string& path);  // .nii or .nii.gz (gzread reads both)

// Throws InputError naming the first NaN/Inf voxel (i j k c) and how many there are, or
// a size mismatch between dims/ncomp and data.
void validateImage(const Image& image, const std::string& what);

// Bytes of a .nii file (uncompressed). Int16 with `step` 1 requires integral values in
// [-32768, 32767]; with another step (> 0) the stored integers are round(value / step) and
// scl_slope = step, so a reader gets the value back to within step / 2 (a displacement
// field in mm at step 0.01 keeps 0.005 mm). Out-of-range values are never clamped
// (InputError). Float32 ignores `step`. Throws for non-finite data or geometry.
std::string formatNifti(const Image& image, NiftiDatatype type = NiftiDatatype::Float32, double step = 1.0);
// Atomic; gzip-compressed when the path ends in ".gz".
void writeNifti(const std::string& path, const Image& image, NiftiDatatype type = NiftiDatatype::Float32, double step = 1.0);

}  // namespace orosim::core
