/* The spin-rate law in C: a template for your own controller (docs/your-controller.md).
 *
 * The same law and the same arithmetic, in the same order, as the built-in one
 * (controllers/src/laws/spin_rate.rs): tangential remote-unit forces
 * F_i = k_t (W_des - W) (n x b_i)/|n x b_i|, saturated at the force limit, and with a rigid
 * hub the hub torque k_c (W_des - W_hub) about the hub axis, saturated at the torque limit.
 * Compiled without floating-point contraction (sdk/c/build.sh passes -ffp-contract=off),
 * its commands equal the Rust law's bit for bit in lockstep (bench/tests/byoc_c.rs).
 *
 *     sdk/c/build.sh sdk/c/examples/spin_rate.c sdk/c/build/spin_rate
 *     esail-bench run configs/scenarios/quickstart-c.toml
 *
 * The bench starts it with the run in the environment (ESAIL_PREFIX, ESAIL_SPIN_RATE_RAD_S,
 * ESAIL_LAW_CONFIG, ...). Options: --k-t X, --k-c X (gains, overriding the law config). */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "esail_sdk.h"

/* The law's settings: the built-in law's defaults (esail_controllers::LawConfig),
   overridden by the law config and then the command line. */
typedef struct SpinRateConfig {
    double k_t;                /* tangential force gain, N per rad/s */
    double k_c;                /* hub torque gain, N m per rad/s */
    double ru_force_n;         /* force limit per remote unit, N */
    double hub_torque_nm;      /* hub torque limit, N m */
    double baseline_voltage_v; /* tether voltage when not commanded, V */
} SpinRateConfig;

static int finite3(const double v[3]) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* |v| as glam computes it: sqrt((x x + y y) + z z). */
static double length3(const double v[3]) {
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* SailGeometry::update: a valid estimate, three units at least, an orbital frame, a unit
   spin axis, finite Euler angles and lever arms. */
static int geometry_ok(const esail_Estimate *e, uint32_t count) {
    if (e->valid == 0 || count < 3) {
        return 0;
    }
    double r = length3(e->hub_pos_helio_m);
    if (!(isfinite(r) && r > 0.0)) {
        return 0;
    }
    double z[3] = {e->hub_pos_helio_m[0] / r, e->hub_pos_helio_m[1] / r, e->hub_pos_helio_m[2] / r};
    /* ECLIPTIC_NORTH x z_o = (0, 0, 1) x z, as glam's cross computes it. */
    double k[3] = {0.0 * z[2] - z[1] * 1.0, 1.0 * z[0] - z[2] * 0.0, 0.0 * z[1] - z[0] * 0.0};
    if (length3(k) < 1e-12) {
        return 0;
    }
    if (!(finite3(e->spin_axis) && fabs(length3(e->spin_axis) - 1.0) < 1e-6 && finite3(e->euler_rad))) {
        return 0;
    }
    for (uint32_t i = 0; i < count; i++) {
        if (!finite3(e->ru_pos_rel_hub_m[i])) {
            return 0;
        }
    }
    return 1;
}

static void law(const esail_Estimate *e, esail_Command *c, void *user) {
    const SpinRateConfig *cfg = (const SpinRateConfig *)user;
    esail_Setpoint setpoint = esail_setpoint();
    uint32_t count = c->n_main; /* min(e->n_main, ESAIL_MAX_MAIN_TETHERS), set by the loop */
    for (uint32_t i = 0; i < ESAIL_MAX_MAIN_TETHERS; i++) {
        c->voltage_v[i] = cfg->baseline_voltage_v;
    }
    if (!geometry_ok(e, count) || !isfinite(e->spin_rate_rad_s)) {
        return; /* actuators = 0: the plant applies the safe input */
    }
    double limit = cfg->ru_force_n;
    double error = setpoint.spin_rate_rad_s - e->spin_rate_rad_s;
    double magnitude = cfg->k_t * error;
    int saturated = 0;
    if (fabs(magnitude) > limit) {
        magnitude = copysign(limit, magnitude);
        saturated = 1;
    }
    const double *n = e->spin_axis;
    for (uint32_t i = 0; i < count; i++) {
        const double *b = e->ru_pos_rel_hub_m[i];
        /* n x b_i, normalised or zero (glam's cross and normalize_or_zero). */
        double t[3] = {n[1] * b[2] - b[1] * n[2], n[2] * b[0] - b[2] * n[0], n[0] * b[1] - b[0] * n[1]};
        double rcp = 1.0 / length3(t);
        if (!(isfinite(rcp) && rcp > 0.0)) {
            rcp = 0.0;
            t[0] = t[1] = t[2] = 0.0;
        }
        c->ru_force_n[i][0] = (t[0] * rcp) * magnitude;
        c->ru_force_n[i][1] = (t[1] * rcp) * magnitude;
        c->ru_force_n[i][2] = (t[2] * rcp) * magnitude;
    }
    c->actuators |= ESAIL_ACTUATOR_THRUST;
    if (e->hub_rate_valid == 1) {
        const double *axis = e->hub_axis;
        double rate = e->hub_angular_velocity_hub_rad_s[2];
        double axis_sq = axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2];
        if (finite3(axis) && isfinite(rate) && axis_sq > 0.5) {
            double torque = cfg->k_c * (setpoint.spin_rate_rad_s - rate);
            if (fabs(torque) > cfg->hub_torque_nm) {
                torque = copysign(cfg->hub_torque_nm, torque);
                saturated = 1;
            }
            c->hub_torque_nm[0] = axis[0] * torque;
            c->hub_torque_nm[1] = axis[1] * torque;
            c->hub_torque_nm[2] = axis[2] * torque;
            c->actuators |= ESAIL_ACTUATOR_HUB_TORQUE;
        }
    }
    c->saturated = saturated ? 1u : 0u;
}

/* Takes `key` of the law config into *value when it is there; 0 on success. */
static int config_number(const char *key, double *value) {
    return esail_law_config_number(NULL, key, value) < 0;
}

/* Parses a --k-t / --k-c value; 0 on success. */
static int parse_gain(const char *option, const char *text, double *value) {
    char *end = NULL;
    double x = text ? strtod(text, &end) : NAN;
    if (!text || end == text || *end != '\0' || !isfinite(x)) {
        fprintf(stderr, "spin_rate: %s needs a finite number, got %s\n", option, text ? text : "nothing");
        return 1;
    }
    *value = x;
    return 0;
}

int main(int argc, char **argv) {
    static SpinRateConfig cfg = {10.0, 10.0, 0.01, 0.01, 20e3};
    if (config_number("spin-rate.k-t", &cfg.k_t) || config_number("spin-rate.k-c", &cfg.k_c) ||
        config_number("limits.ru-force-n", &cfg.ru_force_n) ||
        config_number("limits.hub-torque-nm", &cfg.hub_torque_nm) ||
        config_number("model.baseline-voltage-v", &cfg.baseline_voltage_v)) {
        return ESAIL_EXIT_USAGE;
    }
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--k-t") == 0) {
            if (parse_gain("--k-t", i + 1 < argc ? argv[++i] : NULL, &cfg.k_t)) return ESAIL_EXIT_USAGE;
        } else if (strcmp(argv[i], "--k-c") == 0) {
            if (parse_gain("--k-c", i + 1 < argc ? argv[++i] : NULL, &cfg.k_c)) return ESAIL_EXIT_USAGE;
        } else {
            fprintf(stderr,
                    "usage: %s [--k-t N_PER_RAD_S] [--k-c NM_PER_RAD_S]\n"
                    "The spin-rate law on the esail-bench bus; the bench starts it with the run in\n"
                    "the environment (docs/your-controller.md). Unknown argument: %s\n",
                    argv[0], argv[i]);
            return ESAIL_EXIT_USAGE;
        }
    }
    return esail_serve(law, &cfg);
}
