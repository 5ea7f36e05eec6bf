//! esail_sdk: the C library of esail-bench. A controller written in C or C++ is one callback
//! from an estimate to a command,
//! `void law(const esail_Estimate *estimate, esail_Command *command, void *user)`;
//! `esail_serve(law, user)` joins the run the bench described in the environment and
//! answers every estimate with the callback's command on the one serve loop of the
//! processes (`esail_bus::serve`, as `esail-controller`: ports, Ready/Running/Finished,
//! heartbeat, timed Setpoint and InjectDelay events, lockstep or realtime as the run's
//! services say). The program needs no iceoryx2 knowledge.
//!
//! The C declarations are `sdk/c/include/esail_sdk.h` (hand-written; `tests/c_api.rs`
//! compiles a C program against it and this library and checks each function and the
//! layout of `esail_Settings`); the payload structs are the generated `esail_bus.h`. The
//! walk-through is docs/your-controller.md, the ABI docs/contract.md ("The C library").
//!
//! No Rust panic unwinds into C: each entry point catches it and returns an error status.

mod law;
mod law_config;
mod settings;

pub use law::{CallbackLaw, LawFn, current_setpoint};
pub use law_config::number as law_config_number;
pub use settings::{PATH_CAPACITY, PREFIX_CAPACITY, Setpoint, Settings, SettingsError};

use esail_bus::connect::{Bus, Join, Role};
use esail_bus::runtime::install_termination_handler;
use esail_bus::serve::{ControllerStage, ServeOptions, serve};
use esail_controllers::LawResponder;
use iceoryx2::prelude::{LogLevel, set_log_level_from_env_or};
use std::ffi::{CStr, c_char, c_double, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Duration;

/// Exit status of a clean end: Stop, SIGINT/SIGTERM, or the plant has gone.
pub const EXIT_OK: c_int = 0;
/// Exit status of a failure in the loop (a port refused, an iceoryx2 error, an internal
/// error): the message is on stderr.
pub const EXIT_FAILED: c_int = 1;
/// Exit status of bad arguments or settings (no law, no or an invalid prefix, a bad
/// environment value): the message is on stderr.
pub const EXIT_USAGE: c_int = 2;

/// Runs `f`, turning a panic into `on_panic` (the panic hook has printed the message).
fn guarded<T>(what: &str, on_panic: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
        eprintln!("esail_sdk: internal error in {what} (a panic, reported above)");
        on_panic
    })
}

/// Fills `*settings` from the environment the bench sets (`ESAIL_PREFIX`, the initial
/// setpoint `ESAIL_SAIL_ANGLE_DEG` / `ESAIL_CLOCK_ANGLE_DEG` / `ESAIL_SPIN_RATE_RAD_S`,
/// `ESAIL_LAW_CONFIG`), defaults for the rest. Returns [`EXIT_OK`], or [`EXIT_USAGE`] with a
/// message on stderr naming the variable (`*settings` then unchanged).
///
/// # Safety
/// `settings` is NULL (an error) or points to writable memory of an `esail_Settings`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn esail_settings_from_env(settings: *mut Settings) -> c_int {
    guarded("esail_settings_from_env", EXIT_FAILED, || {
        if settings.is_null() {
            eprintln!("esail_sdk: esail_settings_from_env: settings is NULL");
            return EXIT_USAGE;
        }
        match Settings::from_vars(|k| std::env::var(k).ok()) {
            Ok(s) => {
                // SAFETY: non-null, and the caller's contract makes it writable.
                unsafe { settings.write(s) };
                EXIT_OK
            }
            Err(e) => {
                eprintln!("esail_sdk: {e}");
                EXIT_USAGE
            }
        }
    })
}

/// Serves `law` in the run the environment describes: `esail_settings_from_env`, then
/// [`esail_serve_with`]. Returns the process's exit status (see there).
///
/// # Safety
/// As [`esail_serve_with`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn esail_serve(law: Option<LawFn>, user: *mut c_void) -> c_int {
    guarded("esail_serve", EXIT_FAILED, || {
        match Settings::from_vars(|k| std::env::var(k).ok()) {
            // SAFETY: the caller's contract is esail_serve_with's.
            Ok(settings) => unsafe { esail_serve_with(&settings, law, user) },
            Err(e) => {
                eprintln!("esail_sdk: {e}");
                EXIT_USAGE
            }
        }
    })
}

/// Joins the run `settings.prefix` as its controller and answers each estimate by calling
/// `law(estimate, command, user)` on this thread, until Stop, SIGINT/SIGTERM (it installs
/// the handler) or the plant's end. `command` arrives with `n_main` set and every output and
/// bit zero; the loop fills header, `source` and link fields after the call. Returns
/// [`EXIT_OK`] on a clean end, [`EXIT_FAILED`] or [`EXIT_USAGE`] with a message on stderr.
///
/// # Safety
/// `settings` is NULL (an error) or a valid `esail_Settings`; `law` is NULL (an error) or a
/// function safe to call with valid pointers and `user` on this thread; it must not unwind
/// (a C++ exception escaping it aborts the process).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn esail_serve_with(
    settings: *const Settings,
    law: Option<LawFn>,
    user: *mut c_void,
) -> c_int {
    guarded("esail_serve_with", EXIT_FAILED, || {
        // SAFETY: NULL or valid, by the caller's contract.
        let Some(settings) = (unsafe { settings.as_ref() }) else {
            eprintln!("esail_sdk: esail_serve_with: settings is NULL");
            return EXIT_USAGE;
        };
        let Some(law) = law else {
            eprintln!("esail_sdk: esail_serve: the law is NULL");
            return EXIT_USAGE;
        };
        let prefix = match settings.prefix() {
            Ok(prefix) => prefix,
            Err(e) => {
                eprintln!("esail_sdk: {e}");
                return EXIT_USAGE;
            }
        };
        install_termination_handler();
        set_log_level_from_env_or(LogLevel::Error);
        let join = if settings.join_timeout_s > 0.0 && settings.join_timeout_s.is_finite() {
            Join::Existing {
                timeout: Duration::from_secs_f64(settings.join_timeout_s),
            }
        } else {
            Join::existing()
        };
        let bus = match Bus::open(&prefix, Role::Controller, join) {
            Ok(bus) => bus,
            Err(e @ esail_bus::connect::ConnectError::Name(_)) => {
                eprintln!("esail_sdk: {e}");
                return EXIT_USAGE;
            }
            Err(e) => {
                eprintln!("esail_sdk: joining run {prefix:?}: {e}");
                return EXIT_FAILED;
            }
        };
        let setpoint = settings.setpoint.into();
        law::set_current_setpoint(setpoint);
        // SAFETY: the caller's contract on `law` and `user`.
        let callback = unsafe { CallbackLaw::new(law, user) };
        let mut responder = LawResponder::new(Box::new(callback), setpoint);
        let options = ServeOptions {
            log: settings.log != 0,
            ..ServeOptions::default()
        };
        match serve(&bus, ControllerStage, &mut responder, options) {
            Ok(outcome) => {
                if options.log {
                    eprintln!(
                        "esail_sdk: {} commands, {} estimates lost",
                        outcome.answered, outcome.lost
                    );
                }
                EXIT_OK
            }
            Err(e) => {
                eprintln!("esail_sdk: serving run {prefix:?}: {e}");
                EXIT_FAILED
            }
        }
    })
}

/// The setpoint in force: inside the law, the one this estimate is answered for (timed
/// Setpoint events already applied); outside, the last one a serve loop of this thread used
/// (before any, the built-in default: 55°, 90°, 0.0045 rad/s).
#[unsafe(no_mangle)]
pub extern "C" fn esail_setpoint() -> Setpoint {
    guarded(
        "esail_setpoint",
        Setpoint::from(esail_controllers::Setpoint::default()),
        current_setpoint,
    )
}

/// Reads the number at the dotted `key` ("spin-rate.k-t") of the TOML file `path` (NULL or
/// empty: `ESAIL_LAW_CONFIG`) into `*value`. Returns 1 when found, 0 when the key is absent
/// or there is no law config (`*value` unchanged), -1 with a message on stderr naming the
/// file and key when the file does not read or parse or the value is not a number.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `key` a NUL-terminated string; `value` points
/// to a writable double.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn esail_law_config_number(
    path: *const c_char,
    key: *const c_char,
    value: *mut c_double,
) -> c_int {
    guarded("esail_law_config_number", -1, || {
        if key.is_null() || value.is_null() {
            eprintln!("esail_sdk: esail_law_config_number: key or value is NULL");
            return -1;
        }
        // SAFETY: NUL-terminated by the caller's contract.
        let key = unsafe { CStr::from_ptr(key) }.to_string_lossy();
        let path = if path.is_null() {
            std::env::var("ESAIL_LAW_CONFIG").unwrap_or_default()
        } else {
            // SAFETY: as above.
            unsafe { CStr::from_ptr(path) }
                .to_string_lossy()
                .into_owned()
        };
        let path = if path.is_empty() {
            match std::env::var("ESAIL_LAW_CONFIG") {
                Ok(p) if !p.is_empty() => p,
                _ => return 0,
            }
        } else {
            path
        };
        match law_config::number(&path, &key) {
            Ok(Some(x)) => {
                // SAFETY: non-null and writable by the caller's contract.
                unsafe { value.write(x) };
                1
            }
            Ok(None) => 0,
            Err(e) => {
                eprintln!("esail_sdk: {e}");
                -1
            }
        }
    })
}
