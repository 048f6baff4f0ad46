#pragma once
// Volume of a sphere inside each cell of an axis-aligned block of cells (the `divided`
// porosity scheme). Pure geometry, no grid or particle types.
//
// Method. At most one face per axis strictly inside the sphere (always the case when the
// diameter is below the cell size, and the mapping's hot path): the cell volumes are exact
// closed forms (spherical caps, and for two or three cut axes the wedge and corner volumes
// obtained by integrating the disk-corner area analytically; see octants() in the .cpp),
// evaluated with a ~1-ulp atan. Otherwise (larger spheres): the volume in cell (i, j, k)
// is the integral over x of the exact area of the
// disk cross-section (radius sqrt(r^2 - x^2)) inside the cell's (y, z) rectangle. The areas
// are closed forms (circular segments and corner regions). The x-integral is split at every
// point where the integrand is not smooth (cell faces, and where the cross-section circle
// becomes tangent to a y or z face or passes through a y-z cell corner) and done with
// 6-point Gauss-Legendre per piece; the integrand keeps an algebraic (x0 - x)^(3/2) end
// behaviour at tangency points, which limits the error to about 1e-5 of the sphere volume
// (measured in tests/coupling). Cut by faces of one axis only, the result is the exact
// spherical-cap formula. Callers normalise the volumes (see mapping.cpp), so the solid
// volume is conserved to round-off whatever the quadrature error.
#include <span>

namespace cgc::coupling {

/// Volume of a sphere of radius r [m] below the plane x = t (t relative to the centre):
/// pi (r + t)^2 (2 r - t) / 3, with t clipped to [-r, r] [m^3].
double sphere_volume_below(double r, double t);

/// Area [m^2] of the disk of radius rho centred at the origin with y < b and z < c
/// (b, c may be +-infinity).
double disk_quadrant_area(double rho, double b, double c);

/// Volumes [m^3] of the sphere of radius r centred at the origin inside the cells of the
/// block with face coordinates xf[0..nx], yf[0..ny], zf[0..nz] (increasing, relative to the
/// centre). out has nx*ny*nz entries, cell (i, j, k) at i + nx (j + ny k). Faces beyond
/// the sphere are allowed; parts of the sphere outside [xf[0], xf[nx]] x ... get no volume.
void sphere_block_overlaps(double r, std::span<const double> xf, std::span<const double> yf,
                           std::span<const double> zf, std::span<double> out);

namespace detail {
/// Exact volumes [m^3] of the 8 parts of the sphere of radius r centred at the origin cut
/// by the planes x = a, y = b, z = c (any signs; |.| >= r means no cut): out[sx + 2 sy + 4 sz],
/// s = 1 above the plane. Used by sphere_block_overlaps and the mapping's fast path.
void sphere_octant_volumes(double r, double a, double b, double c, double* out);
}  // namespace detail

}  // namespace cgc::coupling
