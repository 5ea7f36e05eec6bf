/* Exercises every function of esail_sdk.h, compiled against the header and linked with the
   library by tests/c_api.rs, which checks what it prints. MODE is the first argument. */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "esail_sdk.h"

static void law(const esail_Estimate *e, esail_Command *c, void *user) {
    (void)e;
    (void)c;
    (void)user;
}

static void print_setpoint(const char *what, esail_Setpoint s) {
    printf("%s %.17g %.17g %.17g\n", what, s.sail_angle_rad, s.clock_angle_rad, s.spin_rate_rad_s);
}

int main(int argc, char **argv) {
    const char *mode = argc > 1 ? argv[1] : "";
    if (strcmp(mode, "layout") == 0) {
        printf("size %zu align %zu\n", sizeof(esail_Settings), (size_t)ESAIL_ALIGNOF(esail_Settings));
        printf("setpoint %zu join_timeout_s %zu log %zu reserved %zu prefix %zu law_config %zu\n",
               offsetof(esail_Settings, setpoint), offsetof(esail_Settings, join_timeout_s),
               offsetof(esail_Settings, log), offsetof(esail_Settings, reserved),
               offsetof(esail_Settings, prefix), offsetof(esail_Settings, law_config));
        printf("setpoint_size %zu\n", sizeof(esail_Setpoint));
        return 0;
    }
    if (strcmp(mode, "settings") == 0) {
        esail_Settings s;
        memset(&s, 0xAB, sizeof s);
        int rc = esail_settings_from_env(&s);
        printf("rc %d\n", rc);
        if (rc == ESAIL_EXIT_OK) {
            print_setpoint("setpoint", s.setpoint);
            printf("join_timeout_s %.17g log %u\n", s.join_timeout_s, s.log);
            printf("prefix [%s]\nlaw_config [%s]\n", s.prefix, s.law_config);
        }
        printf("null %d\n", esail_settings_from_env(NULL));
        return 0;
    }
    if (strcmp(mode, "setpoint") == 0) {
        print_setpoint("setpoint", esail_setpoint());
        return 0;
    }
    if (strcmp(mode, "config") == 0 && argc == 4) {
        double value = -1.0;
        int rc = esail_law_config_number(strcmp(argv[2], "-") == 0 ? NULL : argv[2], argv[3], &value);
        printf("rc %d value %.17g\n", rc, value);
        return 0;
    }
    if (strcmp(mode, "serve-null-law") == 0) {
        return esail_serve(NULL, NULL);
    }
    if (strcmp(mode, "serve") == 0) {
        return esail_serve(law, NULL);
    }
    if (strcmp(mode, "serve-with-timeout") == 0) {
        esail_Settings s;
        if (esail_settings_from_env(&s) != ESAIL_EXIT_OK) {
            return 99;
        }
        s.join_timeout_s = 0.3;
        return esail_serve_with(&s, law, NULL);
    }
    if (strcmp(mode, "serve-null-settings") == 0) {
        return esail_serve_with(NULL, law, NULL);
    }
    fprintf(stderr, "api_check: unknown mode %s\n", mode);
    return 100;
}
