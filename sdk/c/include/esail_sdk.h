/* esail_sdk.h: the C library of esail-bench (libesail_sdk.a, crate sdk/c).
 *
 * A controller in C or C++ is one function from an estimate to a command; esail_serve()
 * joins the run the bench started it in and calls it for every estimate, on the same
 * serve loop as the built-in controller (ports, status and heartbeat, timed Setpoint and
 * InjectDelay events, lockstep or realtime as the run is). No iceoryx2 code of yours.
 *
 *     #include "esail_sdk.h"
 *     static void law(const esail_Estimate *e, esail_Command *c, void *user) {
 *         esail_Setpoint sp = esail_setpoint();
 *         ...                               (c->ru_force_n[i], c->actuators |= ...)
 *     }
 *     int main(void) { return esail_serve(law, NULL); }
 *
 * Build: sdk/c/build.sh my_law.c my_law  (docs/your-controller.md, "In C").
 * The ABI is described in docs/contract.md, "The C library". Hand-written: the tests
 * (sdk/c/tests/c_api.rs) compile a program against this header and the library and check
 * every function and the layout of esail_Settings. C11, also valid C++11. */
#ifndef ESAIL_SDK_H
#define ESAIL_SDK_H

#include <stdint.h>
#include "esail_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return values of esail_serve, esail_serve_with and esail_settings_from_env: use them as
   the process's exit status. */
#define ESAIL_EXIT_OK 0     /* a clean end: Stop, SIGINT/SIGTERM, or the plant has gone */
#define ESAIL_EXIT_FAILED 1 /* the loop failed (a port refused, an iceoryx2 error); message on stderr */
#define ESAIL_EXIT_USAGE 2  /* bad arguments or settings (no law, bad prefix, bad ESAIL_* value); message on stderr */

#define ESAIL_SETTINGS_PREFIX_CAPACITY 72u  /* bytes of esail_Settings.prefix, with the NUL */
#define ESAIL_SETTINGS_PATH_CAPACITY 4096u  /* bytes of esail_Settings.law_config, with the NUL */

/* What the law is asked to reach. */
typedef struct esail_Setpoint {
    double sail_angle_rad;  /* desired sail angle, rad */
    double clock_angle_rad; /* desired clock angle, rad */
    double spin_rate_rad_s; /* desired spin rate, rad/s */
} esail_Setpoint;

/* How the controller joins its run; esail_settings_from_env() fills it as the bench set
   the environment, a program may change any field before esail_serve_with(). */
typedef struct esail_Settings {
    esail_Setpoint setpoint; /* until the first timed Setpoint event (ESAIL_SAIL_ANGLE_DEG,
                                ESAIL_CLOCK_ANGLE_DEG in rad, ESAIL_SPIN_RATE_RAD_S; unset:
                                55 deg, 90 deg, 0.0045 rad/s) */
    double join_timeout_s;   /* wait at most this long for the run's services, s; <= 0: no limit */
    uint32_t log;            /* 1: join and end lines on stderr (default); 0: silent */
    uint32_t reserved;       /* 0 */
    char prefix[ESAIL_SETTINGS_PREFIX_CAPACITY];   /* run prefix, NUL-terminated (ESAIL_PREFIX) */
    char law_config[ESAIL_SETTINGS_PATH_CAPACITY]; /* law-config path (ESAIL_LAW_CONFIG), "" without */
} esail_Settings;

/* The law: answer `estimate` in `command`. `command` arrives with n_main set and every
   output and bit zero (actuators = 0 is the safe input); set the outputs you drive, their
   bits in `actuators`, and `saturated`. Both pointers are valid during the call only. Do
   not let a C++ exception escape (the process aborts). */
typedef void (*esail_law_fn)(const esail_Estimate *estimate, esail_Command *command, void *user);

/* Fills *settings from the environment. ESAIL_EXIT_OK, or ESAIL_EXIT_USAGE with a message
   naming the variable (then *settings is unchanged). */
int esail_settings_from_env(esail_Settings *settings);

/* Serves `law` (with `user` passed through) in the run of the environment until it ends;
   returns the exit status. Installs a SIGINT/SIGTERM handler (they end the loop cleanly). */
int esail_serve(esail_law_fn law, void *user);

/* The same with explicit settings. */
int esail_serve_with(const esail_Settings *settings, esail_law_fn law, void *user);

/* The setpoint in force: inside the law, the one for this estimate (timed Setpoint events
   already applied); outside, the last one a serve loop of this thread used. */
esail_Setpoint esail_setpoint(void);

/* The number at the dotted `key` ("spin-rate.k-t") of the TOML file `path` (NULL or "":
   ESAIL_LAW_CONFIG) into *value: 1 found, 0 absent or no law config (*value unchanged),
   -1 on an unreadable file or a value that is not a number (message on stderr). */
int esail_law_config_number(const char *path, const char *key, double *value);

#ifdef __cplusplus
}
#endif

#endif /* ESAIL_SDK_H */
