#include "app/checkpoint.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "core/bytes.hpp"
#include "core/error.hpp"

namespace cgc::coupler {
namespace {

template <typename IO, typename D>
void dem_image(IO& io, D& p) {
  io.item(p.position);
  const std::size_t n = p.position.size();
  io.sized(n, "particles", p.velocity, p.radius);
  io.item(p.angular_velocity);  // only as fresh as the last answer that carried it
  io.item(p.kinetic_energy, p.max_overlap_ratio, p.max_overlap_particle, p.mean_contacts, p.bed_height, p.bulk_packing_fraction,
          p.compute_seconds, p.steps_done, p.partial, p.changed);
  io.sized(p.changed.size(), "changed particles", p.changed_from_position, p.changed_from_velocity);
  io.item(p.sleep);
  io.item(p.removed, p.newly_removed, p.removed_total, p.removed_mass);
}

template <typename IO, typename G>
void gas_image(IO& io, G& g) {
  io.item(g.velocity);
  io.sized(g.velocity.size(), "gas fields", g.pressure, g.pressure_gradient);
  io.item(g.iterations, g.residual, g.compute_seconds, g.held);
}

/// Everything in CouplerState, in one order for both directions.
template <typename IO, typename S>
void state_image(IO& io, S& s) {
  io.item(s.tick, s.coupling_steps);
  dem_image(io, s.particles);
  gas_image(io, s.gas);
  io.item(s.porosity);
  io.sized(s.particles.position.size(), "particle properties", s.fine_diameter, s.density, s.volume);
  io.item(s.total_mass, s.initial_bed_height);
  auto& b = s.series;
  io.item(b.time);
  io.sized(b.time.size(), "bed series", b.pressure_gradient, b.pressure_drop, b.porosity, b.rms_speed, b.bed_height);
  io.item(s.stop.reason, s.stop.precision_reached, s.stats, s.costs, s.skipped);
  auto& h = s.hold;
  io.item(h.change, h.velocity_before, h.gradient_before, h.porosity_solved, h.solved_at, h.held_since);
  io.item(s.interval);
  io.item(s.floor.hits, s.floor.lowest_cell, s.floor.lowest, s.floor.shares);
}

/// The run's time base and where run.h5 stands, in one order for both directions.
template <typename IO, typename C>
void head_image(IO& io, C& c) {
  io.item(c.tick, c.time_step, c.ticks_per_coupling, c.output.rows, c.output.frames, c.frames);
}

/// Every scalar of a YAML document by its dotted path (list entries as path.N).
void flatten(const YAML::Node& node, const std::string& path, std::map<std::string, std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) flatten(kv.second, path.empty() ? kv.first.as<std::string>() : path + "." + kv.first.as<std::string>(), out);
  } else if (node.IsSequence()) {
    for (std::size_t k = 0; k < node.size(); ++k) flatten(node[k], path + "." + std::to_string(k), out);
  } else if (node.IsScalar()) {
    out[path] = node.Scalar();
  }
}

/// The first key (outside resume_free_keys()) whose value differs between two scene texts.
std::string first_difference(const std::string& a, const std::string& b) {
  std::map<std::string, std::string> fa, fb;
  try {
    flatten(YAML::Load(a), "", fa);
    flatten(YAML::Load(b), "", fb);
  } catch (const YAML::Exception&) {
    return "the scene text";
  }
  const auto& free = resume_free_keys();
  auto counts = [&](const std::string& key) { return std::find(free.begin(), free.end(), key) == free.end(); };
  for (const auto& [key, value] : fa)
    if (counts(key) && (!fb.count(key) || fb[key] != value))
      return key + " (" + value + " in the checkpoint, " + (fb.count(key) ? fb[key] : "absent") + " now)";
  for (const auto& [key, value] : fb)
    if (counts(key) && !fa.count(key)) return key + " (absent in the checkpoint, " + value + " now)";
  return "a key's form (the same values written differently)";
}

}  // namespace

std::string checkpoint_path(const std::string& out_dir) { return out_dir + "/checkpoint.h5"; }

std::string save_state(const CouplerState& s) {
  ByteWriter o;
  state_image(o, s);
  return o.take();
}

void load_state(std::string_view image, CouplerState& s) {
  ByteReader in(image, "the coupler's checkpoint");
  state_image(in, s);
  in.finish();
  const std::size_t n = s.particles.position.size();
  for (std::uint32_t i : s.particles.changed)
    if (i >= n) throw RunError(in.what() + ": a changed particle past the particles");
  for (std::uint32_t i : s.particles.newly_removed)
    if (i >= s.particles.removed.size()) throw RunError(in.what() + ": a removed particle past the particles");
  if (!(s.particles.removed.empty() || s.particles.removed.size() == n))
    throw RunError(in.what() + ": the removed particles' flags of another length");
}

void write_checkpoint(const std::string& out_dir, const Checkpoint& c, const CouplerState& state) {
  plumbing::CheckpointFile f;
  f.text["layout"] = kCheckpointLayout;
  f.text["scene"] = c.scene_text;
  f.text["scene_hash"] = c.scene_hash;
  f.text["resume_hash"] = c.resume_hash;
  f.text["dem_format"] = c.dem.format;
  f.text["fluid_format"] = c.fluid.format;
  f.text["time"] = std::to_string(static_cast<double>(c.tick) * c.time_step);
  if (c.wall_seconds >= 0.0) f.text["wall_seconds"] = std::to_string(c.wall_seconds);
  f.text["quiet_steps"] = std::to_string(c.quiet_steps);
  ByteWriter head;  // the numbers a resume checks, bit for bit
  head_image(head, c);
  f.images["run"] = head.take();
  f.images["coupler"] = c.state;
  f.images["interphase"] = c.interphase;
  f.images["dem"] = c.dem.state;
  if (!c.fluid.format.empty()) f.images["fluid"] = c.fluid.state;
  const std::uint64_t n = state.particles.position.size();
  auto flat = [](const std::vector<Vec3>& v) {
    return std::vector<double>(&v.data()->x, &v.data()->x + 3 * v.size());
  };
  if (n > 0) {
    f.arrays["/particles/position"] = {flat(state.particles.position), {n, 3}};
    f.arrays["/particles/velocity"] = {flat(state.particles.velocity), {n, 3}};
    f.arrays["/particles/radius"] = {state.particles.radius, {n}};
  }
  plumbing::write_checkpoint_file(checkpoint_path(out_dir), f);
}

Checkpoint read_checkpoint(const std::string& out_dir, const Scene& scene) {
  const std::string path = checkpoint_path(out_dir);
  plumbing::CheckpointFile f;
  try {
    f = plumbing::read_checkpoint_file(path);
  } catch (const RunError& e) {
    throw InputError("--resume", std::string(e.what()) + ": nothing to resume in '" + out_dir + "'");
  }
  auto text = [&](const std::string& key) {
    const auto it = f.text.find(key);
    return it == f.text.end() ? std::string() : it->second;
  };
  if (text("layout") != kCheckpointLayout)
    throw InputError("--resume", path + " is of the layout '" + text("layout") + "'; this coupler reads '" +
                                     kCheckpointLayout + "' (it was written by another version)");
  if (text("resume_hash") != scene.resume_hash)
    throw InputError("--resume", path + " is of another scene: " + first_difference(text("scene"), scene.text) +
                                     " differs (a resumed run may change only run.duration, the timeouts, "
                                     "run.checkpoint_interval and the thread counts)");
  Checkpoint c;
  c.scene_text = text("scene");
  c.scene_hash = text("scene_hash");
  c.resume_hash = text("resume_hash");
  c.dem.format = text("dem_format");
  c.fluid.format = text("fluid_format");
  // A number of the text attributes, absent in a checkpoint of an older coupler (-1 then).
  auto non_negative = [&](const std::string& key, const std::string& what) {
    const std::string value = text(key);
    if (value.empty()) return -1.0;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() + value.size() || !(v >= 0.0))
      throw InputError("--resume", path + " holds an impossible " + what + " '" + value + "' (damaged)");
    return v;
  };
  c.wall_seconds = non_negative("wall_seconds", "wall time");
  if (const double q = non_negative("quiet_steps", "count of quiet steps"); q >= 0.0)
    c.quiet_steps = static_cast<std::size_t>(q);
  try {
    ByteReader head(f.images.at("run"), "the checkpoint's run image");
    head_image(head, c);
    head.finish();
    c.state = f.images.at("coupler");
    c.interphase = f.images.at("interphase");
    c.dem.state = f.images.at("dem");
    if (!c.fluid.format.empty()) c.fluid.state = f.images.at("fluid");
  } catch (const std::out_of_range&) {
    throw InputError("--resume", path + " lacks an image (damaged)");
  } catch (const RunError& e) {
    throw InputError("--resume", e.what());
  }
  if (c.tick <= 0 || !(c.time_step > 0.0) || c.ticks_per_coupling <= 0 || c.output.frames != c.frames.size())
    throw InputError("--resume", path + " holds an impossible time base (damaged)");
  return c;
}

}  // namespace cgc::coupler
