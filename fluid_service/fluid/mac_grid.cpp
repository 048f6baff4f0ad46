#include "fluid/mac_grid.hpp"

#include "core/error.hpp"

namespace cgc::fluid {

MacGrid::MacGrid(const Grid& g) : grid(g), n{g.nx, g.ny, g.nz} {
  if (g.nx < 1 || g.ny < 1 || g.nz < 1)
    throw InputError("fluid.grid", "at least one cell per direction is required");
  const Vec3 s = g.spacing();
  h = {s.x, s.y, s.z};
  if (!(h[0] > 0.0 && h[1] > 0.0 && h[2] > 0.0))
    throw InputError("fluid.grid", "the box must have hi > lo along x, y and z");
  area = {h[1] * h[2], h[0] * h[2], h[0] * h[1]};
  volume = h[0] * h[1] * h[2];
  for (int a = 0; a < 3; ++a) {
    faces[static_cast<std::size_t>(a)].axis = a;
    faces[static_cast<std::size_t>(a)].n = n;
    faces[static_cast<std::size_t>(a)].n[static_cast<std::size_t>(a)] += 1;
  }
}

FaceArrays make_face_arrays(const MacGrid& mg, double value) {
  FaceArrays f;
  for (std::size_t a = 0; a < 3; ++a) f[a].assign(mg.faces[a].size(), value);
  return f;
}

}  // namespace cgc::fluid
