#pragma once
// HDF5 output of a run (run.h5, layout in README.md "Output"): root attributes, time
// series appended row by row (buffered, written at every flush), and frames of particles
// and fields. The file is flushed after every frame, so a killed run leaves a readable
// file. Also a minimal reader, for settled beds and tests.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace cgc::plumbing {

/// Particle arrays of one frame, by particle id.
struct FrameParticles {
  const std::vector<Vec3>& position;  ///< [m]
  const std::vector<Vec3>& velocity;  ///< [m/s]
  const std::vector<double>& radius;  ///< [m]
};

/// Cell arrays of one frame (flat index i + nx (j + ny k), stored as [nz][ny][nx]).
struct FrameFields {
  int nx, ny, nz;
  const std::vector<double>& porosity;
  const std::vector<Vec3>& gas_velocity;  ///< [m/s]
  const std::vector<double>& pressure;    ///< [Pa]
};

/// The group of frame `index` in run.h5 ("/frames/<index>"), for the file's readers too.
std::string frame_group(std::size_t index);

class RunFile {
 public:
  /// Creates (or truncates) the file at `path`.
  explicit RunFile(const std::string& path);
  /// Where a resumed run takes up a run file: its first `rows` series rows and `frames`
  /// frames are kept, anything written after them (by the run that was stopped) removed.
  struct Continue {
    std::size_t rows = 0;
    std::size_t frames = 0;
  };
  /// Opens the existing file at `path` and cuts it back to `at`; throws RunError when it
  /// cannot be opened or holds less than `at`.
  RunFile(const std::string& path, Continue at);
  ~RunFile();
  RunFile(const RunFile&) = delete;
  RunFile& operator=(const RunFile&) = delete;

  void set_attribute(const std::string& name, const std::string& value);
  void set_attribute(const std::string& name, double value);

  /// Appends a row of `width` values to /series/<name> (buffered until flush()).
  void append(const std::string& name, const double* values, std::size_t width = 1);
  void append(const std::string& name, double value) { append(name, &value, 1); }
  void append(const std::string& name, const Vec3& v) { append(name, &v.x, 3); }

  /// Writes /frames/<index>/{particles,fields}/... with a `time` attribute, then flushes.
  /// `fields` may be null (a DEM-only run).
  void write_frame(std::size_t index, double time, const FrameParticles& particles,
                   const FrameFields* fields);

  /// Writes a whole dataset at `path` (groups created as needed), shape `dims`.
  void write(const std::string& path, const double* data, const std::vector<std::uint64_t>& dims);

  /// Writes buffered series rows and flushes the file to disk.
  void flush();

  std::size_t frames_written() const { return frames_; }
  /// Leaves the file as it is on disk: nothing is written, flushed or closed again (when the
  /// disk is full, a write could leave it unreadable).
  void abandon() { broken_ = true; }
  /// Rows of the series `name` on disk and pending.
  std::size_t rows(const std::string& name) const;

 private:
  struct Series {
    std::size_t width = 1;
    std::size_t rows_on_disk = 0;
    std::vector<double> pending;
  };
  /// Runs a write; on a failure the file is left as it was after its last flush (broken_:
  /// no write, flush or close touches it again) and the error names it.
  template <typename F>
  void guarded(F&& write);
  void write_pending();
  /// Removes the frames from `index` on (Continue).
  void remove_frames_from(std::size_t index);
  void write_frame_data(std::size_t index, double time, const FrameParticles& particles,
                        const FrameFields* fields);
  std::string path_;
  std::int64_t file_ = -1;
  bool broken_ = false;
  std::map<std::string, Series> series_;
  std::size_t frames_ = 0;
};

/// A checkpoint file (checkpoint.h5): text attributes, opaque byte images (each a uint8
/// dataset under /images), and plain arrays for people to read (not needed to resume).
struct CheckpointFile {
  std::map<std::string, std::string> text;
  std::map<std::string, std::string> images;
  std::map<std::string, std::pair<std::vector<double>, std::vector<std::uint64_t>>> arrays;
};

/// Writes `file` at `path` atomically: into `path`.tmp, fsync'ed, then renamed over `path`
/// (and the directory fsync'ed), so that `path` is always a whole checkpoint, the new one
/// or the one before. Throws RunError naming the file and the system's error.
void write_checkpoint_file(const std::string& path, const CheckpointFile& file);

/// Reads the attributes and images of a checkpoint file (not the arrays); throws RunError
/// when it cannot be read.
CheckpointFile read_checkpoint_file(const std::string& path);

/// A dataset read back: values in C order and the shape.
struct Dataset {
  std::vector<double> values;
  std::vector<std::uint64_t> dims;
};

/// Reads dataset `name` of the HDF5 file at `path`; throws InputError naming `field`
/// (the scene key that pointed at the file) when the file or dataset is missing.
Dataset read_dataset(const std::string& path, const std::string& name, const std::string& field);

/// True when the HDF5 file at `path` opens and holds `name` (a dataset or group whose
/// parent groups exist).
bool has_dataset(const std::string& path, const std::string& name);

/// Reads a string attribute of the root group ("" when absent).
std::string read_attribute(const std::string& path, const std::string& name);

}  // namespace cgc::plumbing
