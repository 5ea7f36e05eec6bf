//! Timed bench events: queued when received, applied at the first step with
//! `t >= header.sim_time_s` (so lockstep runs stay deterministic). No IO.
//!
//! ```
//! use esail_bus::events::TimedEvents;
//! use esail_bus::{BenchControl, ControlKind};
//! let mut queue = TimedEvents::with_capacity(8);
//! let mut wind = BenchControl::new(ControlKind::SolarWind);
//! wind.header.sim_time_s = 10.0;
//! wind.values[0] = 8e5;
//! queue.push(wind);
//! assert!(queue.pop_due(9.99).is_none());
//! assert_eq!(queue.pop_due(10.0).unwrap().values[0], 8e5);
//! ```

use crate::BenchControl;

/// Events waiting for their simulated time, in time order (ties keep arrival order).
#[derive(Debug, Clone)]
pub struct TimedEvents {
    pending: Vec<BenchControl>,
}

impl TimedEvents {
    /// An empty queue with room for `capacity` events (the bench sends at most 48).
    pub fn with_capacity(capacity: usize) -> Self {
        TimedEvents {
            pending: Vec::with_capacity(capacity),
        }
    }

    /// Queues `event` by its `header.sim_time_s`.
    pub fn push(&mut self, event: BenchControl) {
        let t = event.header.sim_time_s;
        let at = self.pending.partition_point(|e| e.header.sim_time_s <= t);
        self.pending.insert(at, event);
    }

    /// The earliest event due at simulated time `t_s` (s), if any. Call until `None`.
    pub fn pop_due(&mut self, t_s: f64) -> Option<BenchControl> {
        if self
            .pending
            .first()
            .is_some_and(|e| e.header.sim_time_s <= t_s)
        {
            Some(self.pending.remove(0))
        } else {
            None
        }
    }

    /// Events waiting.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// True when none waits.
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ControlKind;

    fn at(t: f64, index: u32) -> BenchControl {
        let mut e = BenchControl::new(ControlKind::Setpoint);
        e.header.sim_time_s = t;
        e.index = index;
        e
    }

    #[test]
    fn events_come_out_in_time_order_and_ties_in_arrival_order() {
        let mut q = TimedEvents::with_capacity(4);
        q.push(at(5.0, 0));
        q.push(at(1.0, 1));
        q.push(at(5.0, 2));
        assert_eq!(q.pop_due(0.5).map(|e| e.index), None);
        assert_eq!(q.pop_due(7.0).map(|e| e.index), Some(1));
        assert_eq!(q.pop_due(7.0).map(|e| e.index), Some(0));
        assert_eq!(q.pop_due(7.0).map(|e| e.index), Some(2));
        assert!(q.is_empty());
    }
}
