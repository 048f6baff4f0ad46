// Fuzz target: any text as a scene file. It is parsed as YAML and read into a validated
// Scene by the coupler's reader (coupler --check's path: every key's type and range,
// unknown keys, lists, overrides of nothing, the fill, the memory and count checks).
// Refusals are InputError (or YAML's parse errors); anything else is a finding. A fill of
// more than 10^5 particles is skipped: making millions of lattice points is slow, not
// hostile, and the memory bound on the count is tested in SceneErrors.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "app/scene.hpp"
#include "core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;
  }
  try {
    const YAML::Node& d = doc;  // const: looking up creates no keys
    const YAML::Node count = d["particles"]["fill"]["count"];
    if (count && count.IsScalar() && !(count.as<double>(0.0) <= 1e5)) return 0;
  } catch (const YAML::Exception&) {  // not sections all the way down: no fill to skip
  }
  try {
    (void)cgc::coupler::read_scene(cgc::plumbing::SceneReader::with_overrides(doc, {}));
  } catch (const cgc::InputError&) {
  } catch (const YAML::Exception&) {  // a value yaml-cpp cannot convert where a text is read
  }
  return 0;
}
