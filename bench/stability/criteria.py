#!/usr/bin/python3
"""The analytic stability criteria that the maps of docs/STABILITY.md are set beside.

usage: bench/stability/criteria.py [KEY=VALUE ...]

  e.g. bench/stability/criteria.py k=1e6 e=0.1 v0=1.8
       bench/stability/criteria.py d_f=0.001 dx=0.005 dt=1e-3

Keys (defaults: the paper's resolved 6 mm bed, PAPER.md section 4): d (simulated diameter),
d_f (fine diameter, coarse grain), rho_s, rho_g, eta, k, e, mu, eps (bed porosity), v0
(superficial inflow), v_imp (impact speed; default: the interstitial gas speed v0 / eps
capped at 1 m/s), dx (gas cell), dt (coupling interval = gas step), frac (DEM step /
contact time), height (settled bed).

Prints, with their formulas:
  contact: t_c = pi / sqrt(k/m_eff - (c/2m_eff)^2), the DEM step frac t_c, the explicit
           stable bound of a dense packing (a grain on z = 6 springs: 2 / sqrt(z k / m),
           damped), the static overlap under the bed's weight and the overlap of a
           head-on impact at v_imp, v_imp sqrt(m_eff / k), both over d;
  drag:    Re = rho_g eps |u_r| d_f / eta, Di Felice's f (drag over Stokes drag),
           tau_p = rho_s d_f^2 / (18 eta f) (a particle's relaxation), the volumetric
           exchange coefficient beta = rho_s (1 - eps) / tau_p and the gas's relaxation
           tau_g = rho_g eps / beta (what the explicit exchange must resolve: beta dt /
           (rho_g eps) < 2), dt / tau_p and dt / tau_g;
  gas:     convective CFL (v0 / eps) dt / dx, viscous number nu dt / dx^2 (nu = eta / rho_g),
           cell-to-particle volume ratio dx^3 / (pi/6 d^3);
  bed:     Ergun's gradient, the bed weight (1 - eps)(rho_s - rho_g) g and the lift-off
           velocity where they meet.
"""
import math
import sys

DEFAULTS = {"d": 0.006, "d_f": None, "rho_s": 1000.0, "rho_g": 1.2, "eta": 1.8e-5, "k": 1.0e4, "e": 0.5,
            "mu": 0.1, "eps": 0.41, "v0": 1.0, "v_imp": None, "dx": 0.01, "dt": 1.0e-3, "frac": 0.05,
            "height": 0.2, "g": 9.81}


def contact(p):
    m = p["rho_s"] * math.pi / 6 * p["d"] ** 3
    m_eff = m / 2
    ln_e = math.log(p["e"]) if p["e"] < 1 else 0.0
    zeta = -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)
    c = 2 * zeta * math.sqrt(p["k"] * m_eff)
    t_c = math.pi / math.sqrt(p["k"] / m_eff - (c / (2 * m_eff)) ** 2)
    z = 6  # springs on a grain of a dense packing
    omega = math.sqrt(z * p["k"] / m)
    zeta_z = c * z / (2 * m * omega)
    bound = 2 / omega * (math.sqrt(1 + zeta_z ** 2) - zeta_z)  # the damped oscillator's explicit bound
    # Static: the weight of the column above a grain of the lowest layer, (1 - eps) rho_s g H
    # per cross-section d^2, carried by about three contacts below it.
    load = (1 - p["eps"]) * p["rho_s"] * p["g"] * p["height"] * p["d"] ** 2 / 3
    v_imp = p["v_imp"] if p["v_imp"] is not None else min(p["v0"] / p["eps"], 1.0)
    return {"m": m, "m_eff": m_eff, "zeta": zeta, "c_n": c, "t_c": t_c, "dem_step": p["frac"] * t_c,
            "stable_bound_dense": bound, "bound_over_t_c": bound / t_c,
            "static_overlap_ratio": load / p["k"] / p["d"], "v_imp": v_imp,
            "impact_overlap_ratio": v_imp * math.sqrt(m_eff / p["k"]) / p["d"]}


def di_felice_f(re, eps):
    """Di Felice's drag over the Stokes drag 3 pi eta d u_r of one particle at porosity eps."""
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2)
    return (0.63 * math.sqrt(re) + 4.8) ** 2 / 24 * eps ** (1 - chi)


def drag(p):
    d_f = p["d_f"] or p["d"]
    u_r = p["v0"] / p["eps"]  # interstitial slip of a bed at rest
    re = p["rho_g"] * p["eps"] * u_r * d_f / p["eta"]
    f = di_felice_f(re, p["eps"])
    tau_p = p["rho_s"] * d_f ** 2 / (18 * p["eta"] * f)
    beta = p["rho_s"] * (1 - p["eps"]) / tau_p
    tau_g = p["rho_g"] * p["eps"] / beta
    return {"s": p["d"] / d_f, "Re": re, "f": f, "tau_p": tau_p, "beta": beta, "tau_g": tau_g,
            "dt_over_tau_p": p["dt"] / tau_p, "dt_over_tau_g": p["dt"] / tau_g,
            "explicit_exchange_limit_dt": 2 * tau_g}


def gas(p):
    nu = p["eta"] / p["rho_g"]
    u = p["v0"] / p["eps"]
    return {"interstitial_speed": u, "cfl": u * p["dt"] / p["dx"], "viscous_number": nu * p["dt"] / p["dx"] ** 2,
            "cell_to_particle_volume": p["dx"] ** 3 / (math.pi / 6 * p["d"] ** 3)}


def bed(p):
    d_f = p["d_f"] or p["d"]
    eps, v0 = p["eps"], p["v0"]

    def ergun(v):
        return p["rho_g"] * v ** 2 / d_f * (1 - eps) / eps ** 3 * (150 * p["eta"] * (1 - eps) / (p["rho_g"] * v * d_f) + 1.75)

    weight = (1 - eps) * (p["rho_s"] - p["rho_g"]) * p["g"]
    lo, hi = 1e-6, 100.0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ergun(mid) < weight else (lo, mid)
    return {"ergun": ergun(v0), "weight": weight, "lift_off_velocity": lo}


def main(argv):
    p = dict(DEFAULTS)
    for a in argv:
        if "=" not in a or a.split("=")[0] not in p:
            print(__doc__.strip(), file=sys.stderr)
            return 2
        k, v = a.split("=", 1)
        p[k] = float(v)
    try:
        for name, part in (("contact", contact), ("drag", drag), ("gas", gas), ("bed", bed)):
            print(f"{name}: " + ", ".join(f"{k} {v:.4g}" for k, v in part(p).items()))
    except BrokenPipeError:  # | head
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
