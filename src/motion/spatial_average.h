// Spatial regularisation of tagged-MRI displacements (first seed, Sec. 2.3): the mean of the
// displacement vectors in a sphere of given radius (2 mm by default) around a point.
//
// The sphere is sampled on the field's own voxel lattice centred on the point: the offsets
// o = A n (A the affine's linear part, n integer) with |o| <= radius, each sampled by
// trilinear interpolation. The stencil is symmetric (o and -o), so an affine field is
// reproduced exactly; at a voxel centre the samples are the voxels themselves, so N
// independent noisy voxels average to a variance 1/N of one. Samples whose position is
// outside the grid are left out (the average is then one-sided within `radius` of the
// grid's faces); the centre sample is always taken, by the field's outside policy. A
// radius below the shortest voxel spacing leaves only the centre: plain interpolation.
#pragma once
#include <vector>

#include "src/motion/displacement_field.h"

namespace orosim::motion {

constexpr double kDefaultAveragingRadiusMm = 2.0;

// The stencil offsets (mm) in the field's lattice; the first is the centre (0 0 0).
// InputError for a negative or non-finite radius.
std::vector<Vec3> sphereStencil(const DisplacementField& u, double radiusMm);

// The mean displacement around point x (mm). `samples`, if given, receives how many stencil
// points contributed.
Vec3 sphereAverage(const DisplacementField& u, const Vec3& x, double radiusMm = kDefaultAveragingRadiusMm,
                   int* samples = nullptr, const core::Image* roi = nullptr);

// sphereAverage at every voxel centre (with a roi: at the voxels in it; the others keep u).
DisplacementField sphereAverageField(const DisplacementField& u, double radiusMm = kDefaultAveragingRadiusMm,
                                     const core::Image* roi = nullptr);

}  // namespace orosim::motion
