#include "app/scheme.hpp"

#include <chrono>

#include "core/error.hpp"

namespace cgc::coupler {
namespace {

/// A scheme that couples a gas: the two services and the coupler's interphase work.
class GasScheme : public CouplingScheme {
 protected:
  explicit GasScheme(const SchemeParts& p)
      : dem_(p.dem), fluid_(*p.fluid), interphase_(*p.interphase), hold_(p.hold) {}

  /// A step in which nothing can change (run.skip.quiet_steps): the DEM's last answer had
  /// nothing move and every particle asleep (none can wake: no force changes while the gas
  /// is held and nothing moved), the gas was held and may stay held over this step. Each
  /// service would answer what it answered last, so it is not asked: the step is counted
  /// as a held one, and the services are advanced over it later (catch_up). The bits of
  /// every result are those of the steps taken one by one.
  bool quiet_step(Tick next, CouplerState& s) {
    if (!hold_.quiet_steps || !s.gas.held) return false;
    const DemState& p = s.particles;
    const auto present = static_cast<long long>(p.position.size()) - p.removed_total;
    // Every particle asleep: the DEM skips its steps whole, so nothing can move in them (an
    // awake particle at rest over one interval might not stay so).
    if (!p.unchanged() || !p.newly_removed.empty() || p.sleep.asleep != present) return false;
    // The services wait for the coupler's next message at most run.step_timeout + 10 s:
    // after a second of quiet steps they are brought up before another.
    constexpr double kLongestQuiet = 1.0;  // [s] of wall time
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    if ((s.behind_from >= 0 && now - s.behind_since > kLongestQuiet) || !may_hold(hold_, s, next)) return false;
    // A held step's own bookkeeping, which finds nothing to do: no mapping (nothing moved)
    // and no force to send (every one kept), each counted as skipped.
    interphase_.map_porosity(s);
    interphase_.held_forces(s);
    note_held(s);
    if (s.behind_from < 0) {
      s.behind_from = s.tick;
      s.behind_since = now;
    }
    ++s.quiet_steps;
    return true;
  }

 public:
  void catch_up(bool with_angular_velocity, CouplerState& s) override {
    if (s.behind_from < 0) return;
    const Tick from = s.behind_from;
    s.behind_from = -1;
    fluid_.hold(from, s.tick);
    dem_.advance(from, s.tick, with_angular_velocity);
    fluid_.await_fields(s.tick, s.gas);
    dem_.await_state(s.tick, s.particles);
    if (s.particles.partial && !s.particles.changed.empty())  // not what the quiet steps assumed
      throw RunError("dem_service: particles moved in the coupling steps from t = " +
                     std::to_string(static_cast<double>(from) * hold_.tick_seconds) + " s to " +
                     std::to_string(static_cast<double>(s.tick) * hold_.tick_seconds) +
                     " s, in which every particle was asleep and no force changed");
  }

 protected:
  /// The gas half of a step from s.tick to `next`, up to sending the fluid its Advance:
  /// held steady (app/gas_hold.hpp) or solved. True when held.
  bool start_gas(Tick next, CouplerState& s) {
    interphase_.map_porosity(s);
    if (may_hold(hold_, s, next)) {
      note_held(s);
      fluid_.hold(s.tick, next);
      return true;
    }
    note_solving(hold_, s);
    fluid_.send_exchange(s.tick, interphase_.exchange(s));
    fluid_.advance(s.tick, next);
    return false;
  }
  /// The forces for the DEM: of the particles that moved only while the gas is held.
  ForcesOut particle_forces(bool held, bool exact, CouplerState& s) {
    return held ? interphase_.held_forces(s) : interphase_.forces(s, exact);
  }
  void finish_gas(bool held, Tick next, CouplerState& s) {
    fluid_.await_fields(next, s.gas);
    if (!held) note_solved(hold_, s);
  }

  DemPeer& dem_;
  FluidPeer& fluid_;
  Interphase& interphase_;
  GasHoldRule hold_;
};

/// The gas advances first on the solid phase of the step's start; then the particles
/// advance under the new gas fields. The exchange is then exact: the particles get
/// minus what the gas got. A held gas is the same at the step's end as at its start, so
/// the DEM is sent its forces and Advance before the fluid's answer (the fluid and the
/// DEM then work at once, as in the parallel scheme, with the same forces).
class Serial final : public GasScheme {
 public:
  explicit Serial(const SchemeParts& p) : GasScheme(p) {}
  void step(Tick next, bool with_angular_velocity, CouplerState& s) override {
    if (quiet_step(next, s)) return;  // the spins, if asked for, are the last answer's
    catch_up(false, s);
    const bool held = start_gas(next, s);
    if (!held) finish_gas(held, next, s);
    dem_.send_forces(s.tick, particle_forces(held, /*exact=*/true, s));
    dem_.advance(s.tick, next, with_angular_velocity);
    if (held) finish_gas(held, next, s);
    dem_.await_state(next, s.particles);
  }
};

/// Jacobi: both advance at once from the step's start, the particles under the gas
/// fields of that start (one coupling interval older than in the serial scheme).
class Parallel final : public GasScheme {
 public:
  explicit Parallel(const SchemeParts& p) : GasScheme(p) {}
  void step(Tick next, bool with_angular_velocity, CouplerState& s) override {
    if (quiet_step(next, s)) return;  // the spins, if asked for, are the last answer's
    catch_up(false, s);
    const bool held = start_gas(next, s);
    dem_.send_forces(s.tick, particle_forces(held, /*exact=*/false, s));
    dem_.advance(s.tick, next, with_angular_velocity);
    finish_gas(held, next, s);
    dem_.await_state(next, s.particles);
  }
};

/// No gas: the DEM advances on its own (no fluid force is sent).
class DemOnly final : public CouplingScheme {
 public:
  explicit DemOnly(const SchemeParts& p) : dem_(p.dem) {}
  void step(Tick next, bool with_angular_velocity, CouplerState& s) override {
    dem_.advance(s.tick, next, with_angular_velocity);
    dem_.await_state(next, s.particles);
  }

 private:
  DemPeer& dem_;
};

template <typename Scheme>
std::unique_ptr<CouplingScheme> make(const SchemeParts& p) {
  return std::make_unique<Scheme>(p);
}

}  // namespace

const Registry<SchemeFactory>& coupling_schemes() {
  static const Registry<SchemeFactory> registry = [] {
    Registry<SchemeFactory> r;
    r.add(
        "serial", [] { return SchemeFactory{&make<Serial>}; },
        "gas first, then the particles under the new gas (staggered; the exchange is exact)");
    r.add(
        "parallel", [] { return SchemeFactory{&make<Parallel>}; },
        "gas and particles at once, the particles under the gas of the step's start (Jacobi)");
    r.add(
        "dem_only", [] { return SchemeFactory{&make<DemOnly>}; }, "no gas: the DEM alone");
    return r;
  }();
  return registry;
}

std::unique_ptr<CouplingScheme> make_scheme(const std::string& name, const SchemeParts& parts,
                                            const std::string& field) {
  const SchemeFactory factory = coupling_schemes().make(name, field);
  if (name != "dem_only" && (parts.fluid == nullptr || parts.interphase == nullptr))
    throw InputError(field,
                     "the '" + name + "' scheme couples a gas, but the scene has no fluid model");
  return factory(parts);
}

}  // namespace cgc::coupler
