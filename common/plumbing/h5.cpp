#include "plumbing/h5.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

// HDF5 keeps no state to clean up at exit: a file left open after a write error (a full
// disk) is not flushed again by the library's atexit handler, which crashed there; what is
// on disk is the file as of its last successful flush.
const bool kNoAtexit = (H5dont_atexit(), true);

/// The innermost message of HDF5's error stack (the system's reason, e.g. "No space left
/// on device"), or "".
std::string h5_reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e->desc != nullptr && e->desc[0] != '\0') *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &reason);
  // A failed system call's description names the call's every argument; keep its message.
  const std::string tag = "error message = '";
  if (const auto at = reason.find(tag); at != std::string::npos) {
    const auto from = at + tag.size();
    reason = reason.substr(from, reason.find('\'', from) - from);
  }
  return reason;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) {
    const std::string why = h5_reason();
    throw RunError("HDF5: cannot " + what + (why.empty() ? "" : " (" + why + ")"));
  }
}
hid_t check_id(hid_t id, const std::string& what) {
  if (id < 0) check(-1, what);
  return id;
}

/// Opens group `path`, creating it and its parents when missing.
hid_t open_groups(hid_t file, const std::string& path) {
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t g = H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0
                ? H5Gopen2(file, path.c_str(), H5P_DEFAULT)
                : H5Gcreate2(file, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  return check_id(g, "open group " + path);
}

void write_dataset(hid_t file, const std::string& path, const double* data,
                   const std::vector<hsize_t>& dims) {
  const auto slash = path.rfind('/');
  hid_t parent = slash == 0 || slash == std::string::npos ? H5Gopen2(file, "/", H5P_DEFAULT)
                                                          : open_groups(file, path.substr(0, slash));
  hid_t space = check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                         "create dataspace for " + path);
  const std::string leaf = path.substr(slash + 1);
  hid_t ds = check_id(H5Dcreate2(parent, leaf.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT),
                      "create dataset " + path);
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count > 0) check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + path);
  H5Dclose(ds);
  H5Sclose(space);
  H5Gclose(parent);
}

void string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);  // NULLTERM: the size includes the terminator
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  H5Tset_cset(type, H5T_CSET_UTF8);
  hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  hid_t a = check_id(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                     "create attribute " + name);
  check(H5Awrite(a, type, value.c_str()), "write attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

/// An HDF5 iteration callback collecting the names it visits into a std::vector<std::string>.
template <typename Info>
herr_t collect_name(hid_t, const char* name, const Info*, void* names) {
  static_cast<std::vector<std::string>*>(names)->push_back(name);
  return 0;
}

/// The string attribute `name` of `obj` ("" when absent or not a string).
std::string string_attribute_of(hid_t obj, const std::string& name) {
  std::string out;
  if (H5Aexists(obj, name.c_str()) > 0) {
    hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
    hid_t type = H5Aget_type(a);
    const std::size_t size = H5Tget_size(type);
    std::vector<char> buf(size + 1, '\0');
    if (H5Tget_class(type) == H5T_STRING && H5Aread(a, type, buf.data()) >= 0) out = buf.data();
    H5Tclose(type);
    H5Aclose(a);
  }
  return out;
}

void double_attribute(hid_t obj, const std::string& name, double value) {
  hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  hid_t a = check_id(H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT),
                     "create attribute " + name);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
  H5Aclose(a);
  H5Sclose(space);
}

}  // namespace

std::string frame_group(std::size_t index) { return "/frames/" + std::to_string(index); }

RunFile::RunFile(const std::string& path) : path_(path) {
  (void)kNoAtexit;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions, not stderr dumps
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw RunError("cannot create " + path);
}

RunFile::RunFile(const std::string& path, Continue at) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) throw RunError("cannot open " + path + " to continue it (missing or damaged)");
  // Every series (datasets under /series, at any depth) back to `at.rows`.
  std::vector<std::string> names;
  if (H5Lexists(file_, "/series", H5P_DEFAULT) > 0) {
    hid_t g = check_id(H5Gopen2(file_, "/series", H5P_DEFAULT), "open /series of " + path);
    auto visit = [](hid_t group, const char* name, const H5L_info_t*, void* data) -> herr_t {
      H5O_info_t info;
      if (H5Oget_info_by_name(group, name, &info, H5P_DEFAULT) >= 0 && info.type == H5O_TYPE_DATASET)
        static_cast<std::vector<std::string>*>(data)->push_back(name);
      return 0;
    };
    H5Lvisit(g, H5_INDEX_NAME, H5_ITER_INC, visit, &names);
    H5Gclose(g);
  }
  for (const std::string& name : names) {
    const std::string where = "/series/" + name;
    hid_t ds = check_id(H5Dopen2(file_, where.c_str(), H5P_DEFAULT), "open " + where + " of " + path);
    hid_t space = H5Dget_space(ds);
    hsize_t dims[2] = {0, 1};
    const int rank = H5Sget_simple_extent_ndims(space);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    H5Sclose(space);
    if (dims[0] < at.rows) {
      H5Dclose(ds);
      throw RunError(path + ": the series " + name + " holds " + std::to_string(dims[0]) +
                     " rows, fewer than the checkpoint's " + std::to_string(at.rows));
    }
    dims[0] = at.rows;
    check(H5Dset_extent(ds, dims), "cut back " + where + " of " + path);
    H5Dclose(ds);
    Series& s = series_[name];
    s.width = rank == 2 ? dims[1] : 1;
    s.rows_on_disk = at.rows;
  }
  for (std::size_t k = 0; k < at.frames; ++k)
    if (H5Lexists(file_, frame_group(k).c_str(), H5P_DEFAULT) <= 0)
      throw RunError(path + " has no frame " + std::to_string(k) + " of the checkpoint's " + std::to_string(at.frames));
  frames_ = at.frames;
  remove_frames_from(at.frames);
}

void RunFile::remove_frames_from(std::size_t index) {
  for (std::size_t k = index; H5Lexists(file_, frame_group(k).c_str(), H5P_DEFAULT) > 0; ++k)
    check(H5Ldelete(file_, frame_group(k).c_str(), H5P_DEFAULT), "remove " + frame_group(k));
  frames_ = std::min(frames_, index);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush the run file");
}

std::size_t RunFile::rows(const std::string& name) const {
  const auto it = series_.find(name);
  return it == series_.end() ? 0 : it->second.rows_on_disk + it->second.pending.size() / it->second.width;
}

RunFile::~RunFile() {
  if (broken_) return;  // left as on disk after its last flush (see kNoAtexit)
  try {
    flush();
  } catch (...) {
    return;
  }
  if (file_ >= 0) H5Fclose(file_);
}

template <typename F>
void RunFile::guarded(F&& write) {
  if (broken_) throw RunError(path_ + " can no longer be written (an earlier write failed)");
  try {
    write();
  } catch (const RunError& e) {
    broken_ = true;
    throw RunError(std::string(e.what()) + " in " + path_);
  }
}

void RunFile::set_attribute(const std::string& name, const std::string& value) {
  string_attribute(file_, name, value);
}
void RunFile::set_attribute(const std::string& name, double value) { double_attribute(file_, name, value); }

void RunFile::append(const std::string& name, const double* values, std::size_t width) {
  Series& s = series_[name];
  if (s.pending.empty() && s.rows_on_disk == 0) s.width = width;
  CGC_ASSERT(s.width == width, "series " + name + " changed width");
  s.pending.insert(s.pending.end(), values, values + width);
}

void RunFile::flush() {
  if (file_ < 0 || broken_) return;
  guarded([&] { write_pending(); });
}

void RunFile::write_pending() {
  for (auto& [name, s] : series_) {
    if (s.pending.empty()) continue;
    const std::string path = "/series/" + name;
    const hsize_t rows = s.pending.size() / s.width;
    const int rank = s.width == 1 ? 1 : 2;
    hid_t ds;
    if (s.rows_on_disk == 0 && H5Lexists(file_, path.c_str(), H5P_DEFAULT) <= 0) {
      hid_t group = open_groups(file_, "/series");
      hsize_t dims[2] = {0, s.width}, maxdims[2] = {H5S_UNLIMITED, s.width}, chunk[2] = {1024, s.width};
      hid_t space = H5Screate_simple(rank, dims, maxdims);
      hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(dcpl, rank, chunk);
      hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
      H5Pset_create_intermediate_group(lcpl, 1);  // names like "particle_0/velocity"
      ds = check_id(H5Dcreate2(group, name.c_str(), H5T_NATIVE_DOUBLE, space, lcpl, dcpl, H5P_DEFAULT),
                    "create series " + name);
      H5Pclose(lcpl);
      H5Pclose(dcpl);
      H5Sclose(space);
      H5Gclose(group);
    } else {
      ds = check_id(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), "open series " + name);
    }
    hsize_t newdims[2] = {s.rows_on_disk + rows, s.width};
    check(H5Dset_extent(ds, newdims), "extend series " + name);
    hid_t fspace = H5Dget_space(ds);
    hsize_t start[2] = {s.rows_on_disk, 0}, count[2] = {rows, s.width};
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
    hid_t mspace = H5Screate_simple(rank, count, nullptr);
    check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, s.pending.data()),
          "append to series " + name);
    H5Sclose(mspace);
    H5Sclose(fspace);
    H5Dclose(ds);
    s.rows_on_disk += rows;
    s.pending.clear();
  }
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush the run file");
}

void RunFile::write(const std::string& path, const double* data, const std::vector<std::uint64_t>& dims) {
  guarded([&] { write_dataset(file_, path, data, std::vector<hsize_t>(dims.begin(), dims.end())); });
}

void RunFile::write_frame(std::size_t index, double time, const FrameParticles& p,
                          const FrameFields* f) {
  guarded([&] { write_frame_data(index, time, p, f); });
  ++frames_;
  flush();
}

void RunFile::write_frame_data(std::size_t index, double time, const FrameParticles& p, const FrameFields* f) {
  const std::string base = frame_group(index);
  const hsize_t n = p.radius.size();
  write_dataset(file_, base + "/particles/position", &p.position.data()->x, {n, 3});
  write_dataset(file_, base + "/particles/velocity", &p.velocity.data()->x, {n, 3});
  write_dataset(file_, base + "/particles/radius", p.radius.data(), {n});
  if (f != nullptr) {
    const hsize_t nz = f->nz, ny = f->ny, nx = f->nx;
    write_dataset(file_, base + "/fields/porosity", f->porosity.data(), {nz, ny, nx});
    write_dataset(file_, base + "/fields/gas_velocity", &f->gas_velocity.data()->x, {nz, ny, nx, 3});
    write_dataset(file_, base + "/fields/pressure", f->pressure.data(), {nz, ny, nx});
  }
  hid_t g = open_groups(file_, base);
  double_attribute(g, "time", time);
  H5Gclose(g);
}

namespace {

[[noreturn]] void system_error(const std::string& what, const std::string& path, int err) {
  throw RunError("cannot " + what + " '" + path + "': " + std::strerror(err));
}

void fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) system_error("open", path, errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    system_error("fsync", path, err);
  }
  ::close(fd);
}

void bytes_dataset(hid_t file, const std::string& path, const std::string& bytes) {
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hsize_t n = bytes.size();
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t ds = H5Dcreate2(file, path.c_str(), H5T_NATIVE_UINT8, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  H5Sclose(space);
  check_id(ds, "create " + path);
  const herr_t st = n ? H5Dwrite(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) : 0;
  H5Dclose(ds);
  check(st, "write " + path);
}

}  // namespace

void write_checkpoint_file(const std::string& path, const CheckpointFile& c) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string tmp = path + ".tmp";
  hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) system_error("create", tmp, errno ? errno : EIO);
  try {
    for (const auto& [name, value] : c.text) string_attribute(file, name, value);
    for (const auto& [name, bytes] : c.images) bytes_dataset(file, "/images/" + name, bytes);
    for (const auto& [name, array] : c.arrays)
      write_dataset(file, name, array.first.data(), std::vector<hsize_t>(array.second.begin(), array.second.end()));
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush " + tmp);
  } catch (const std::exception& e) {
    H5Fclose(file);
    std::remove(tmp.c_str());
    throw RunError(std::string(e.what()) + " (writing the checkpoint " + tmp + ")");
  }
  if (H5Fclose(file) < 0) {
    std::remove(tmp.c_str());
    throw RunError("HDF5: cannot close the checkpoint " + tmp + " (disk full?)");
  }
  fsync_path(tmp, false);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) system_error("rename the checkpoint onto", path, errno);
  const auto slash = path.rfind('/');
  fsync_path(slash == std::string::npos ? "." : path.substr(0, slash + 1), true);
}

CheckpointFile read_checkpoint_file(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw RunError("cannot open the checkpoint '" + path + "' (missing or damaged)");
  // Names first (an iteration may not read what it visits), then the values, in one open.
  std::vector<std::string> attributes, images;
  H5Aiterate2(file, H5_INDEX_NAME, H5_ITER_INC, nullptr, &collect_name<H5A_info_t>, &attributes);
  hid_t group = H5Lexists(file, "/images", H5P_DEFAULT) > 0 ? H5Gopen2(file, "/images", H5P_DEFAULT) : -1;
  if (group >= 0) H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, &collect_name<H5L_info_t>, &images);
  CheckpointFile c;
  for (const std::string& a : attributes) c.text[a] = string_attribute_of(file, a);
  for (const std::string& name : images) {
    hid_t ds = H5Dopen2(group, name.c_str(), H5P_DEFAULT);
    hid_t space = ds >= 0 ? H5Dget_space(ds) : -1;
    const hssize_t n = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
    std::string bytes(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
    const herr_t st = n > 0 ? H5Dread(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) : 0;
    if (space >= 0) H5Sclose(space);
    if (ds >= 0) H5Dclose(ds);
    if (ds < 0 || n < 0 || st < 0) {
      H5Gclose(group);
      H5Fclose(file);
      throw RunError("cannot read /images/" + name + " of the checkpoint '" + path + "'");
    }
    c.images[name] = std::move(bytes);
  }
  if (group >= 0) H5Gclose(group);
  H5Fclose(file);
  return c;
}

Dataset read_dataset(const std::string& path, const std::string& name, const std::string& field) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(field, "cannot open HDF5 file '" + path + "'");
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) {
    H5Fclose(file);
    throw InputError(field, "'" + path + "' has no dataset " + name);
  }
  hid_t ds = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  hid_t space = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  Dataset out;
  std::size_t count = 1;
  for (hsize_t d : dims) { out.dims.push_back(d); count *= d; }
  out.values.resize(count);
  herr_t st = count ? H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data()) : 0;
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(file);
  if (st < 0) throw InputError(field, "cannot read " + name + " from '" + path + "'");
  return out;
}

bool has_dataset(const std::string& path, const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return false;
  const bool found = H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0;
  H5Fclose(file);
  return found;
}

std::string read_attribute(const std::string& path, const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return "";
  const std::string out = string_attribute_of(file, name);
  H5Fclose(file);
  return out;
}

}  // namespace cgc::plumbing
