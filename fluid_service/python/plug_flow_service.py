#!/usr/bin/python3
"""A fluid service in Python: the `plug_flow` gas model behind the cgcosim protocol.

This is the worked example of docs/PROTOCOL.md for anyone adapting their own CFD code:
everything a fluid service must do is in `serve()` (about 60 lines), and the numerics in
`PlugFlow.advance()` are a line-by-line port of fluid_service/fluid/plug_flow.cpp, in the
same order of floating-point operations, so that a run with this service gives the same
numbers as the C++ `plug_flow` model to the last bit.

usage: plug_flow_service.py --connect ENDPOINT [--pb2-dir DIR] [--timeout SECONDS]

Needs Debian's python3-zmq and python3-protobuf, and cgcosim_pb2.py generated from
proto/cgcosim.proto (the build puts it in BUILD/proto/python; --pb2-dir points there).
"""
import argparse
import os
import socket
import struct
import sys

import zmq

PROGRAM = "plug_flow_service.py 0.1.0"
CHECKPOINT_FORMAT = "plug_flow_service.py 1"  # the layout of PlugFlow.checkpoint()
PROTOCOL_VERSION = 3  # proto/cgcosim.proto, PROTOCOL_VERSION_CURRENT


class PlugFlow:
    """One-dimensional gas flow along y (fluid_service/fluid/plug_flow.hpp)."""

    def __init__(self, f):
        self.nx, self.ny, self.nz = f.nx, f.ny, f.nz
        self.h = (f.box_hi.y - f.box_lo.y) / self.ny
        self.inflow = list(zip(f.inflow_time, f.inflow_velocity))
        n = self.nx * self.ny * self.nz
        self.velocity = [0.0] * (3 * n)
        self.pressure = [0.0] * n
        self.gradient = [0.0] * (3 * n)
        self.eps_old = None

    def inflow_at(self, t):
        """Piecewise-linear schedule, held before the first and after the last point."""
        pts = self.inflow
        if not pts:
            return 0.0
        if t <= pts[0][0]:
            return pts[0][1]
        for i in range(1, len(pts)):
            if t <= pts[i][0]:
                (t0, v0), (t1, v1) = pts[i - 1], pts[i]
                return v0 + (v1 - v0) * (t - t0) / (t1 - t0) if t1 > t0 else v1
        return pts[-1][1]

    def advance(self, t, dt, porosity, solid_velocity, beta):
        nx, ny, nz, h = self.nx, self.ny, self.nz, self.h
        eps, bet, src = [0.0] * ny, [0.0] * ny, [0.0] * ny
        per_layer = float(nx) * nz
        for k in range(nz):
            for j in range(ny):
                for i in range(nx):
                    c = i + nx * (j + ny * k)
                    eps[j] += porosity[c]
                    bet[j] += beta[c]
                    src[j] += beta[c] * solid_velocity[3 * c + 1]
        for j in range(ny):
            eps[j] /= per_layer
            bet[j] /= per_layer
            src[j] /= per_layer
        if self.eps_old is None:
            self.eps_old = list(eps)
        flux, grad = [0.0] * (ny + 1), [0.0] * (ny + 1)
        flux[0] = self.inflow_at(t + dt)
        for j in range(ny):
            flux[j + 1] = flux[j] - h * (eps[j] - self.eps_old[j]) / dt
        for m in range(1, ny + 1):
            top = m == ny
            ef = eps[m - 1] if top else 0.5 * (eps[m - 1] + eps[m])
            bf = bet[m - 1] if top else 0.5 * (bet[m - 1] + bet[m])
            sf = src[m - 1] if top else 0.5 * (src[m - 1] + src[m])
            grad[m] = -(bf * flux[m] / ef - sf) / ef
        grad[0] = grad[1] if ny > 1 else grad[ny]
        p = [0.0] * ny
        p[ny - 1] = -grad[ny] * 0.5 * h
        for m in range(ny - 1, 0, -1):
            p[m - 1] = p[m] - grad[m] * h
        for k in range(nz):
            for j in range(ny):
                for i in range(nx):
                    c = i + nx * (j + ny * k)
                    self.velocity[3 * c:3 * c + 3] = [0.0, 0.5 * (flux[j] + flux[j + 1]) / eps[j], 0.0]
                    self.pressure[c] = p[j]
                    self.gradient[3 * c:3 * c + 3] = [0.0, 0.5 * (grad[j] + grad[j + 1]), 0.0]
        self.eps_old = eps


    def checkpoint(self):
        """Everything the next advance depends on, as bytes: the previous layer porosities
        (none before the first step) and the fields."""
        eps = self.eps_old if self.eps_old is not None else []
        arrays = [eps, self.velocity, self.pressure, self.gradient]
        head = struct.pack("<q", -1 if self.eps_old is None else len(eps))
        return head + b"".join(struct.pack(f"<{len(a)}d", *a) for a in arrays)

    def restore(self, state):
        n = self.nx * self.ny * self.nz
        (m,) = struct.unpack_from("<q", state, 0)
        layers = max(m, 0)
        if m not in (-1, self.ny) or len(state) != 8 + 8 * (layers + 7 * n):
            raise RuntimeError(f"the checkpoint does not fit a plug_flow model of {n} cells")
        values = struct.unpack_from(f"<{layers + 7 * n}d", state, 8)
        self.eps_old = None if m < 0 else list(values[:layers])
        self.velocity = list(values[layers:layers + 3 * n])
        self.pressure = list(values[layers + 3 * n:layers + 4 * n])
        self.gradient = list(values[layers + 4 * n:])


class Link:
    """The service's end of the transport: a DEALER named `fluid`, versioned and numbered."""

    def __init__(self, endpoint, wire):
        self.wire = wire
        self.sock = zmq.Context.instance().socket(zmq.DEALER)
        self.sock.setsockopt(zmq.ROUTING_ID, b"fluid")
        self.sock.setsockopt(zmq.LINGER, 1000)
        self.sock.setsockopt(zmq.HEARTBEAT_IVL, 1000)
        self.sock.setsockopt(zmq.HEARTBEAT_TIMEOUT, 6000)
        self.sock.setsockopt(zmq.HEARTBEAT_TTL, 6000)
        self.sock.connect(endpoint)
        self.sent = 0
        self.received = 0

    def send(self, envelope):
        self.sent += 1
        envelope.protocol_version = PROTOCOL_VERSION
        envelope.sequence = self.sent
        self.sock.send(envelope.SerializeToString())

    def receive(self, timeout_s):
        if not self.sock.poll(int(timeout_s * 1000)):
            raise RuntimeError(f"no message from the coupler for {timeout_s} s")
        e = self.wire.Envelope()
        e.ParseFromString(self.sock.recv())
        if e.protocol_version != PROTOCOL_VERSION:
            raise RuntimeError(f"protocol version {e.protocol_version}, this service speaks {PROTOCOL_VERSION}")
        if e.sequence != self.received + 1:
            raise RuntimeError(f"sequence number {e.sequence}, expected {self.received + 1}")
        self.received = e.sequence
        return e

    def error(self, message, field=""):
        e = self.wire.Envelope()
        e.error.role = self.wire.ROLE_FLUID
        e.error.message = message
        e.error.field = field
        self.send(e)


class BadInput(Exception):
    """A scene setting this service refuses; `field` is its scene key (Error.field)."""

    def __init__(self, field, message):
        super().__init__(message)
        self.field = field


def serve(endpoint, wire, timeout_s):
    link = Link(endpoint, wire)
    hello = wire.Envelope()
    hello.hello.role = wire.ROLE_FLUID
    hello.hello.program = PROGRAM
    hello.hello.host = socket.gethostname()
    hello.hello.pid = os.getpid()
    hello.hello.capabilities.append("model:plug_flow")
    hello.hello.capabilities.append("checkpoint")
    link.send(hello)
    model, tick, tick_seconds, held, restoring = None, 0, 0.0, None, []

    def answer(until):
        e = wire.Envelope()
        e.sim_tick = until
        e.fields.velocity.extend(model.velocity)
        e.fields.pressure.extend(model.pressure)
        e.fields.pressure_gradient.extend(model.gradient)
        link.send(e)

    try:
        while True:
            e = link.receive(timeout_s)
            body = e.WhichOneof("body")
            if body == "setup":
                f = e.setup.fluid
                if f.model != "plug_flow":
                    raise RuntimeError(f"FluidSetup.model '{f.model}' is not offered (only plug_flow)")
                for key in f.options:  # plug_flow has no options of its own
                    raise BadInput(f"fluid.options.{key}", f"plug_flow takes no option '{key}'")
                model, tick_seconds = PlugFlow(f), f.tick_seconds
                if e.setup.receive_timeout_seconds > 0:
                    timeout_s = e.setup.receive_timeout_seconds
                answer(0)
            elif body == "exchange":
                n = model.nx * model.ny * model.nz
                x = e.exchange
                if len(x.porosity) != n or len(x.beta) != n or len(x.solid_velocity) != 3 * n:
                    raise RuntimeError(f"Exchange arrays do not match the {n} cells")
                held = (list(x.porosity), list(x.solid_velocity), list(x.beta))
            elif body == "advance":
                until = e.advance.until_tick
                if e.sim_tick != tick or until <= tick:
                    raise RuntimeError(f"Advance from {e.sim_tick} to {until}, but this service is at {tick}")
                t = float(tick) * tick_seconds
                dt = float(until - tick) * tick_seconds
                model.advance(t, dt, *held)
                tick = until
                answer(until)
            elif body == "checkpoint":  # between two steps: the state, opaque to the coupler
                if e.sim_tick != tick:
                    raise RuntimeError(f"Checkpoint at tick {e.sim_tick}, but this service is at {tick}")
                image, part = model.checkpoint(), 4 << 20  # in parts of at most 4 MiB
                parts = max(1, -(-len(image) // part))
                for k in range(parts):
                    c = wire.Envelope()
                    c.sim_tick = tick
                    c.checkpoint_state.format = CHECKPOINT_FORMAT
                    c.checkpoint_state.state = image[k * part:(k + 1) * part]
                    c.checkpoint_state.part, c.checkpoint_state.parts = k, parts
                    link.send(c)
            elif body == "restore":  # after Setup: go on from a checkpoint of the same scene
                r = e.restore
                if r.format != CHECKPOINT_FORMAT:
                    raise RuntimeError(f"a checkpoint of layout '{r.format}', this service reads '{CHECKPOINT_FORMAT}'")
                if r.part != len(restoring) or r.part >= r.parts:
                    raise RuntimeError(f"Restore part {r.part} of {r.parts}, expected part {len(restoring)}")
                restoring.append(r.state)
                if len(restoring) == r.parts:  # the whole image: go on from it
                    model.restore(b"".join(restoring))
                    tick = e.sim_tick
                    answer(tick)
            elif body == "shutdown":
                return 0
            elif body == "error":
                print(f"[fluid.py] error: the coupler stopped the run: {e.error.message}", file=sys.stderr)
                return 1
            else:
                raise RuntimeError(f"unexpected {body} from the coupler")
    except BadInput as ex:  # a scene setting refused: named, so the run ends as bad input
        print(f"[fluid.py] error: {ex.field}: {ex}", file=sys.stderr)
        link.error(str(ex), ex.field)
        return 2
    except Exception as ex:  # report, then stop: the coupler ends the run cleanly
        print(f"[fluid.py] error: {ex}", file=sys.stderr)
        link.error(str(ex))
        return 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--connect", required=True, help="the coupler's endpoint")
    ap.add_argument("--pb2-dir", help="folder holding cgcosim_pb2.py")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for Setup")
    args = ap.parse_args()
    if args.pb2_dir:
        sys.path.insert(0, args.pb2_dir)
    import cgcosim_pb2 as wire  # noqa: E402 (generated from proto/cgcosim.proto)
    return serve(args.connect, wire, args.timeout)


if __name__ == "__main__":
    sys.exit(main())
