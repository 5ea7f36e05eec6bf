//! Sensor faults on one remote unit's position as the estimator reads it (the scenario events
//! `position-bias` and `position-dropout`): what they are and how they travel, as one
//! [`ControlKind::PositionFault`] message per window. The estimator library applies them
//! (`esail_estimator::Estimator::add_position_fault`); nothing here is random, so a lockstep
//! run with them is deterministic.

use super::{fault_message, until_s};
use crate::{BenchControl, ControlKind, Vec3};

/// What a position fault does to the unit's reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PositionFaultKind {
    /// A constant offset added to the position read, m, S axes.
    Bias {
        /// The offset, m, S axes.
        bias_m: Vec3,
    },
    /// No reading of the unit at all (position and velocity).
    Dropout,
}

/// A position fault on remote unit `unit` (0-based) for the states of simulated time in
/// [`from_s`, `until_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFault {
    /// Remote unit, 0-based.
    pub unit: u32,
    /// Start, simulated s.
    pub from_s: f64,
    /// End (excluded), simulated s; infinite: to the end of the run.
    pub until_s: f64,
    /// What it does.
    pub kind: PositionFaultKind,
}

const KIND_BIAS: u32 = 1;
const KIND_DROPOUT: u32 = 2;

impl PositionFault {
    /// True for a state of simulated time `t_s`.
    pub fn covers(&self, t_s: f64) -> bool {
        self.from_s <= t_s && t_s < self.until_s
    }

    /// The [`ControlKind::PositionFault`] message: header as a stream fault's (start in
    /// `sim_time_s`, end in `step` as simulated ns), `index` = unit | kind << 8 (1 bias,
    /// 2 dropout), `values[0..3]` the bias, m.
    pub fn encode(&self) -> BenchControl {
        let (code, values) = match self.kind {
            PositionFaultKind::Bias { bias_m: [x, y, z] } => (KIND_BIAS, [x, y, z, 0.0]),
            PositionFaultKind::Dropout => (KIND_DROPOUT, [0.0; 4]),
        };
        fault_message(
            ControlKind::PositionFault,
            (self.unit & 0xff) | code << 8,
            self.from_s,
            self.until_s,
            0,
            values,
        )
    }

    /// The fault of a [`ControlKind::PositionFault`] message (`None` for any other message or
    /// an unknown code).
    pub fn decode(message: &BenchControl) -> Option<PositionFault> {
        if message.kind() != Ok(ControlKind::PositionFault) {
            return None;
        }
        let [x, y, z, _] = message.values;
        let kind = match (message.index >> 8) & 0xff {
            KIND_BIAS => PositionFaultKind::Bias { bias_m: [x, y, z] },
            KIND_DROPOUT => PositionFaultKind::Dropout,
            _ => return None,
        };
        Some(PositionFault {
            unit: message.index & 0xff,
            from_s: message.header.sim_time_s,
            until_s: until_s(message.header.step),
            kind,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_position_fault_survives_the_wire() {
        for fault in [
            PositionFault {
                unit: 4,
                from_s: 10.0,
                until_s: 20.5,
                kind: PositionFaultKind::Bias {
                    bias_m: [0.0, -3.5, 120.0],
                },
            },
            PositionFault {
                unit: 47,
                from_s: 0.0,
                until_s: f64::INFINITY,
                kind: PositionFaultKind::Dropout,
            },
        ] {
            let message = fault.encode();
            assert_eq!(message.kind(), Ok(ControlKind::PositionFault));
            assert_eq!(PositionFault::decode(&message), Some(fault));
            assert!(fault.covers(fault.from_s) && !fault.covers(fault.until_s));
        }
        let other = BenchControl::new(ControlKind::Setpoint);
        assert_eq!(PositionFault::decode(&other), None);
    }
}
