#!/usr/bin/env python3
"""The spin-rate law in Python: a template for your own controller (docs/your-controller.md).

The same law and the same arithmetic, in the same order, as the built-in one
(controllers/src/laws/spin_rate.rs): tangential remote-unit forces
F_i = k_t (Ω_des − Ω) (n × b_i)/‖n × b_i‖, saturated at the force limit, and with a rigid hub
the hub torque k_c (Ω_des − Ω_hub) about the hub axis, saturated at the torque limit. In
lockstep its commands equal the Rust law's bit for bit.

    esail-bench run configs/scenarios/quickstart-python.toml

The bench starts it with the run in the environment (ESAIL_PREFIX, ESAIL_SPIN_RATE_RAD_S,
ESAIL_LAW_CONFIG, ...). Options: --k-t, --k-c (gains, overriding the law config).
"""

import argparse
import math
import os
import sys
import tomllib
from pathlib import Path

# The esail_bench package lives in sdk/python, next to this examples directory.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from esail_bench import bus_types as bt  # noqa: E402
from esail_bench.serve import serve  # noqa: E402

# The built-in law's defaults (esail_controllers::LawConfig): gains, limits, baseline voltage.
DEFAULTS = {"k_t": 10.0, "k_c": 10.0, "ru_force_n": 0.01, "hub_torque_nm": 0.01, "baseline_voltage_v": 20e3}


def config_from(path):
    """The law's settings: the defaults, overridden by a law-config TOML (same keys as the
    built-in law's: [spin-rate] k-t, k-c; [limits] ru-force-n, hub-torque-nm;
    [model] baseline-voltage-v)."""
    cfg = dict(DEFAULTS)
    if path:
        with open(path, "rb") as f:
            t = tomllib.load(f)
        sr, lim, model = t.get("spin-rate", {}), t.get("limits", {}), t.get("model", {})
        cfg["k_t"] = float(sr.get("k-t", cfg["k_t"]))
        cfg["k_c"] = float(sr.get("k-c", cfg["k_c"]))
        cfg["ru_force_n"] = float(lim.get("ru-force-n", cfg["ru_force_n"]))
        cfg["hub_torque_nm"] = float(lim.get("hub-torque-nm", cfg["hub_torque_nm"]))
        cfg["baseline_voltage_v"] = float(model.get("baseline-voltage-v", cfg["baseline_voltage_v"]))
    return cfg


def finite(*xs):
    return all(math.isfinite(x) for x in xs)


def geometry_ok(e, count):
    """SailGeometry::update: a valid estimate, three units at least, an orbital frame, a unit
    spin axis, finite Euler angles and lever arms."""
    if e.valid == 0 or count < 3:
        return False
    hx, hy, hz = e.hub_pos_helio_m
    r = math.sqrt(hx * hx + hy * hy + hz * hz)
    if not (math.isfinite(r) and r > 0.0):
        return False
    zx, zy = hx / r, hy / r
    # ECLIPTIC_NORTH × z_o = (0, 0, 1) × (zx, zy, zz) = (−zy, zx, 0), as glam computes it.
    kx, ky = 0.0 * (hz / r) - zy * 1.0, 1.0 * zx - (hz / r) * 0.0
    if math.sqrt(kx * kx + ky * ky + 0.0 * 0.0) < 1e-12:
        return False
    nx, ny, nz = e.spin_axis
    if not (finite(nx, ny, nz) and abs(math.sqrt(nx * nx + ny * ny + nz * nz) - 1.0) < 1e-6):
        return False
    if not finite(*e.euler_rad):
        return False
    return all(finite(*e.ru_pos_rel_hub_m[i]) for i in range(count))


def make_law(cfg):
    """The law as `serve` calls it: law(estimate, setpoint) -> Command."""

    def law(e, setpoint):
        c = bt.Command()  # zeros: no thrust, no torque
        count = min(e.n_main, bt.MAX_MAIN_TETHERS)
        c.n_main = count
        for i in range(bt.MAX_MAIN_TETHERS):
            c.voltage_v[i] = cfg["baseline_voltage_v"]
        if not geometry_ok(e, count) or not math.isfinite(e.spin_rate_rad_s):
            return c
        limit = cfg["ru_force_n"]
        error = setpoint.spin_rate_rad_s - e.spin_rate_rad_s
        magnitude = cfg["k_t"] * error
        saturated = False
        if abs(magnitude) > limit:
            magnitude = math.copysign(limit, magnitude)
            saturated = True
        nx, ny, nz = e.spin_axis
        for i in range(count):
            bx, by, bz = e.ru_pos_rel_hub_m[i]
            # n × b_i, normalised or zero (glam's cross and normalize_or_zero).
            tx, ty, tz = ny * bz - by * nz, nz * bx - bz * nx, nx * by - bx * ny
            length = math.sqrt(tx * tx + ty * ty + tz * tz)
            rcp = 1.0 / length if length != 0.0 else math.inf
            if math.isfinite(rcp) and rcp > 0.0:
                tx, ty, tz = tx * rcp, ty * rcp, tz * rcp
            else:
                tx, ty, tz = 0.0, 0.0, 0.0
            f = c.ru_force_n[i]
            f[0], f[1], f[2] = tx * magnitude, ty * magnitude, tz * magnitude
        c.actuators |= bt.Actuator.THRUST
        if e.hub_rate_valid == 1:
            ax, ay, az = e.hub_axis
            rate = e.hub_angular_velocity_hub_rad_s[2]
            if finite(ax, ay, az, rate) and ax * ax + ay * ay + az * az > 0.5:
                torque = cfg["k_c"] * (setpoint.spin_rate_rad_s - rate)
                if abs(torque) > cfg["hub_torque_nm"]:
                    torque = math.copysign(cfg["hub_torque_nm"], torque)
                    saturated = True
                c.hub_torque_nm[0], c.hub_torque_nm[1], c.hub_torque_nm[2] = ax * torque, ay * torque, az * torque
                c.actuators |= bt.Actuator.HUB_TORQUE
        c.saturated = 1 if saturated else 0
        return c

    return law


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--k-t", type=float, help="tangential force gain, N per rad/s (default 10)")
    p.add_argument("--k-c", type=float, help="hub torque gain, N·m per rad/s (default 10)")
    args = p.parse_args()
    cfg = config_from(os.environ.get("ESAIL_LAW_CONFIG"))
    if args.k_t is not None:
        cfg["k_t"] = args.k_t
    if args.k_c is not None:
        cfg["k_c"] = args.k_c
    serve(make_law(cfg))


if __name__ == "__main__":
    main()
