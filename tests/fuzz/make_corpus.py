#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_envelope (corpus/envelope/): one valid message of each
kind a service sends or receives, stamped as the transport stamps them, and two broken
ones. The scene corpus (corpus/scene/) is a copy of small scenes of the tree.
    tests/fuzz/make_corpus.py BUILD_DIR   (needs BUILD_DIR/proto/python, Debian's python3-protobuf)
"""
import os
import sys

build = sys.argv[1]
sys.path.insert(0, os.path.join(build, "proto", "python"))
import cgcosim_pb2 as w  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "corpus", "envelope")
os.makedirs(out, exist_ok=True)


def envelope():
    e = w.Envelope()
    e.protocol_version = w.PROTOCOL_VERSION_CURRENT
    e.sequence = 1
    e.sim_tick = 430
    return e


seeds = {}
e = envelope(); e.hello.role = w.ROLE_DEM; e.hello.program = "dem_service 0.1.0"; e.hello.pid = 42
e.hello.capabilities.append("contact:linear_spring_dashpot"); seeds["hello"] = e
e = envelope(); s = e.state
s.position.extend([0.01, 0.02, 0.03, 0.04, 0.05, 0.06]); s.velocity.extend([0.0, -1.0, 0.0, 0.0, -2.0, 0.0])
s.radius.extend([0.001, 0.003]); s.kinetic_energy = 1e-6; s.bed_height = 0.02
s.step.time_step = 1e-4; s.step.ticks_per_step = 10; s.step.contact_time = 2e-3; s.step.stable_time_step = 4e-4
seeds["state"] = e
e = envelope(); s = e.state; s.partial = True; s.changed.extend([1]); s.position.extend([1.0, 2.0, 3.0])
s.velocity.extend([0.0, 0.0, 0.0]); seeds["state_partial"] = e
e = envelope(); f = e.fields; f.velocity.extend([0.0, 0.5, 0.0] * 2); f.pressure.extend([1.0, 2.0])
f.pressure_gradient.extend([0.0, -10.0, 0.0] * 2); seeds["fields"] = e
e = envelope(); e.forces.force.extend([0.0, 1e-3, 0.0]); e.forces.beta.extend([0.1])
e.forces.gas_velocity.extend([0.0, 0.5, 0.0]); seeds["forces"] = e
e = envelope(); x = e.exchange; x.porosity.extend([0.4, 1.0]); x.solid_velocity.extend([0.0] * 6)
x.beta.extend([10.0, 0.0]); seeds["exchange"] = e
e = envelope(); e.error.role = w.ROLE_FLUID; e.error.message = "refused"; e.error.field = "fluid.options.x"
seeds["error"] = e
for name, e in seeds.items():
    with open(os.path.join(out, name), "wb") as f:
        f.write(e.SerializeToString())
with open(os.path.join(out, "truncated"), "wb") as f:
    f.write(seeds["state"].SerializeToString()[:40])
with open(os.path.join(out, "version_99"), "wb") as f:
    e = seeds["hello"]; e.protocol_version = 99; f.write(e.SerializeToString())
