//! The user's C callback as a control law ([`CallbackLaw`]), so it runs on the built-in
//! controller's responder (`esail_controllers::LawResponder`: setpoint in force, timed
//! Setpoint events) and serve loop, and the setpoint the callback reads with
//! `esail_setpoint()` ([`current_setpoint`]).

use crate::settings::Setpoint;
use esail_bus::{Command, Estimate, MAX_MAIN_TETHERS};
use esail_controllers::{ControlLaw, Setpoint as LawSetpoint};
use std::cell::Cell;
use std::ffi::c_void;

/// The C law: `void law(const esail_Estimate *estimate, esail_Command *command, void *user)`.
pub type LawFn =
    unsafe extern "C" fn(estimate: *const Estimate, command: *mut Command, user: *mut c_void);

thread_local! {
    /// The setpoint handed to the callback running on this thread (the last one before and
    /// after a serve loop): what `esail_setpoint()` returns.
    static CURRENT: Cell<LawSetpoint> = Cell::new(LawSetpoint::default());
}

/// The setpoint in force for the law on this thread.
pub fn current_setpoint() -> Setpoint {
    CURRENT.with(Cell::get).into()
}

/// Sets what [`current_setpoint`] returns on this thread (the serve loop's start).
pub fn set_current_setpoint(setpoint: LawSetpoint) {
    CURRENT.with(|c| c.set(setpoint));
}

/// A C callback and its user pointer, answering each estimate.
pub struct CallbackLaw {
    law: LawFn,
    user: *mut c_void,
    saturated_ticks: u64,
}

impl CallbackLaw {
    /// # Safety
    /// `law` must be safe to call with a valid estimate, a valid command and `user`, on the
    /// thread that serves, for as long as the serve loop runs.
    pub unsafe fn new(law: LawFn, user: *mut c_void) -> Self {
        CallbackLaw {
            law,
            user,
            saturated_ticks: 0,
        }
    }
}

// SAFETY: `ControlLaw` asks for `Send`, but the serve loop runs the law on the thread that
// called `esail_serve` only; the user pointer never crosses a thread here.
unsafe impl Send for CallbackLaw {}

impl ControlLaw for CallbackLaw {
    fn name(&self) -> &'static str {
        "C callback (esail_sdk)"
    }

    /// Hands the callback a command with `n_main` set and every output zero, no actuator
    /// bit (the safe input unless the law sets one), the loaned sample's old contents gone.
    fn compute(&mut self, estimate: &Estimate, setpoint: &LawSetpoint, out: &mut Command) {
        out.n_main = estimate.n_main.min(MAX_MAIN_TETHERS as u32);
        out.actuators = 0;
        out.saturated = 0;
        out.ru_force_n = [[0.0; 3]; MAX_MAIN_TETHERS];
        out.voltage_v = [0.0; MAX_MAIN_TETHERS];
        out.hub_torque_nm = [0.0; 3];
        set_current_setpoint(*setpoint);
        // SAFETY: both pointers come from references valid for the call (`new`'s contract
        // covers the callback and `user`).
        unsafe { (self.law)(estimate, out, self.user) };
        if out.saturated != 0 {
            self.saturated_ticks += 1;
        }
    }

    fn saturated_ticks(&self) -> u64 {
        self.saturated_ticks
    }

    fn reset(&mut self) {
        self.saturated_ticks = 0;
    }
}
