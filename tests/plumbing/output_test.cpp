// run.h5: what is written reads back, series grow across flushes, and a
// file is readable after every frame (no close needed, as after a killed run).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "plumbing/h5.hpp"

namespace cgc::plumbing {
namespace {

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "cgc_" + std::to_string(getpid()) + "_" + name;
}

TEST(RunFile, SeriesAndFramesReadBackWhileTheFileIsOpen) {
  const std::string path = temp_path("run.h5");
  RunFile f(path);
  f.set_attribute("scene", "name: test\n");
  for (int i = 0; i < 5; ++i) f.append("time", 0.1 * i);
  f.append("p/velocity", Vec3{1, 2, 3});
  f.flush();
  for (int i = 5; i < 7; ++i) f.append("time", 0.1 * i);
  f.append("p/velocity", Vec3{4, 5, 6});
  const std::vector<Vec3> x = {{0, 1, 2}, {3, 4, 5}}, v = {{0, 0, 0}, {1, 1, 1}};
  const std::vector<double> r = {0.001, 0.003};
  const std::vector<double> eps = {0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  const std::vector<Vec3> u(6, Vec3{0, 1, 0});
  const std::vector<double> p(6, 5.0);
  f.write_frame(0, 0.6, {x, v, r}, nullptr);
  const FrameFields fields{1, 3, 2, eps, u, p};
  f.write_frame(1, 0.7, {x, v, r}, &fields);

  // Read back with the file still open for writing (flushed by write_frame).
  const Dataset t = read_dataset(path, "/series/time", "test");
  ASSERT_EQ(t.values.size(), 7u);
  EXPECT_DOUBLE_EQ(t.values[6], 0.6000000000000001);
  const Dataset vel = read_dataset(path, "/series/p/velocity", "test");
  ASSERT_EQ(vel.dims, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_DOUBLE_EQ(vel.values[5], 6.0);
  const Dataset pos = read_dataset(path, "/frames/1/particles/position", "test");
  EXPECT_EQ(pos.dims, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_DOUBLE_EQ(pos.values[4], 4.0);
  const Dataset por = read_dataset(path, "/frames/1/fields/porosity", "test");
  EXPECT_EQ(por.dims, (std::vector<std::uint64_t>{2, 3, 1}));  // [nz][ny][nx]
  EXPECT_DOUBLE_EQ(por.values[4], 0.8);
  EXPECT_EQ(read_attribute(path, "scene"), "name: test\n");
  EXPECT_THROW(read_dataset(path, "/frames/9/particles/position", "bed.file"), InputError);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cgc::plumbing
