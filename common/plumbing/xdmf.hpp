#pragma once
// The XDMF index of run.h5 (README.md "Output"): an XML file that tells ParaView (and
// other XDMF readers) how to read the frames of run.h5 as a time series of particles and
// gas fields, the heavy data staying in run.h5.
#include <cstddef>
#include <span>
#include <string>

#include "core/grid.hpp"

namespace cgc::plumbing {

/// What the index needs of one frame of run.h5 (RunFile::write_frame).
struct XdmfFrame {
  double time = 0.0;          ///< the frame's `time` attribute [s]
  std::size_t particles = 0;  ///< rows of its particle arrays
};

/// The XDMF document of frames 0, 1, ... of the HDF5 file `h5_name` (a path relative to
/// the document): a temporal collection holding, per frame, the particles and, when
/// `grid` is not null, the gas fields on that grid.
std::string xdmf_document(const std::string& h5_name, std::span<const XdmfFrame> frames,
                          const Grid* grid);

}  // namespace cgc::plumbing
