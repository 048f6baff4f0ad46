// coupler: reads a scene, waits for dem_service (and fluid_service) to connect, runs the
// coupling loop and writes run.h5 and summary.json. scripts/run starts all three.
#include <sys/stat.h>

#include <cstring>
#include <iostream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "orchestrator.hpp"
#include "scene.hpp"

namespace {

constexpr const char* kUsage =
    "usage: coupler SCENE.yaml [--out DIR] [--set key=value ...] [--endpoint ENDPOINT]\n"
    "                          [--log-level L] [--check]\n"
    "       coupler --describe\n"
    "  --out DIR        where run.h5 and summary.json go (default: runs/<scene name>)\n"
    "  --set key=value  overrides a scene key (validated like the file), e.g. --set run.duration=0.5\n"
    "  --endpoint E     where services connect: ipc://PATH or tcp://HOST:PORT\n"
    "                   (default: ipc://DIR/coupler.sock)\n"
    "  --check          validate the scene, print the services it needs and its time base, exit\n"
    "  --describe       print the reference of every scene key (Markdown)\n";

struct Options {
  std::string scene, out, endpoint;
  std::vector<std::string> sets;
  bool check = false, describe = false;
  cgc::log::Level level = cgc::log::Level::kInfo;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw cgc::InputError(a, "needs a value");
      return argv[++i];
    };
    if (a == "--out") o.out = value();
    else if (a == "--set") o.sets.push_back(value());
    else if (a == "--endpoint") o.endpoint = value();
    else if (a == "--log-level") o.level = cgc::log::parse_level(value(), "--log-level");
    else if (a == "--check") o.check = true;
    else if (a == "--describe") o.describe = true;
    else if (a == "--help" || a == "-h") { std::cout << kUsage; std::exit(0); }
    else if (!a.empty() && a[0] == '-') throw cgc::InputError(a, "unknown option\n" + std::string(kUsage));
    else if (o.scene.empty()) o.scene = a;
    else throw cgc::InputError(a, "a second scene file; give one");
  }
  if (o.scene.empty() && !o.describe) throw cgc::InputError("SCENE", std::string("missing\n") + kUsage);
  return o;
}

void make_dirs(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
        throw cgc::InputError("--out", "cannot create directory '" + partial + "': " + std::strerror(errno));
    }
    if (i < path.size()) partial += path[i];
  }
}

}  // namespace

int main(int argc, char** argv) {
  cgc::log::init("coupler");
  try {
    const Options o = parse(argc, argv);
    cgc::log::init("coupler", o.level);
    if (o.describe) {
      std::cout << cgc::plumbing::SceneReader::markdown(cgc::coupler::scene_declarations());
      return cgc::kExitOk;
    }
    cgc::coupler::Scene scene = cgc::coupler::load_scene(o.scene, o.sets);
    const cgc::TimeBase tb = cgc::coupler::time_base(scene);
    if (o.check) {
      std::cout << "services: dem" << (scene.needs_fluid() ? " fluid" : "") << "\n"
                << "particles: " << scene.particles.size() << "\n"
                << "dem_time_step: " << tb.dt << "\n"
                << "dem_steps_per_coupling: " << tb.ticks_per_coupling << "\n"
                << "name: " << scene.name << "\n";
      return cgc::kExitOk;
    }
    const std::string out = o.out.empty() ? "runs/" + scene.name : o.out;
    make_dirs(out);
    std::string endpoint = o.endpoint;
    if (endpoint.empty()) {
      endpoint = "ipc://" + out + "/coupler.sock";
      if (endpoint.size() > 100) endpoint = "ipc:///tmp/cgcosim-" + std::to_string(getpid()) + ".sock";
    }
    cgc::coupler::Orchestrator run(std::move(scene), out, endpoint);
    return run.run();
  } catch (const cgc::InputError& e) {
    cgc::log::error(e.what());
    return cgc::kExitBadInput;
  } catch (const std::exception& e) {
    cgc::log::error(e.what());
    return cgc::kExitRunFailed;
  }
}
