//! The applied-command schedule of a run: per control tick, whether the watchdog flag was set
//! in the state published at that tick and what the plant then applied in the steps up to the
//! next tick (the command answering state `seq`, or the safe input). `esail-plant run
//! --schedule-out FILE` writes it, the bench keeps it in the run's MCAP, and `esail-plant run
//! --forced-schedule FILE` makes a lockstep replay apply exactly the same commands at the same
//! steps ([`CommandLedger::force`](crate::ticks::CommandLedger::force)), which is what lets a
//! realtime run with misses, pauses and watchdog trips be reproduced (docs/replay.md).
//!
//! Why a schedule of its own and not the state's `active_command_state_seq`: that field is
//! written when the state is published, before the command answering it can arrive, so with
//! no actuation delay it does not say what was applied after it.
//!
//! The text form is one line per control tick, `TICK WATCHDOG APPLIED`: `WATCHDOG` is 0 or 1,
//! `APPLIED` the state sequence number of the command applied, `safe`, or `end` for the
//! run's last state (no step follows it). Lines starting with `#` are comments.
//!
//! ```
//! use esail_plant::applied::{Applied, AppliedSchedule};
//! let s = AppliedSchedule::parse("# run 1\n0 0 safe\n1 0 0\n2 1 end\n", "x.schedule").unwrap();
//! assert_eq!(s.entries[1].applied, Applied::Command(0));
//! assert!(s.entries[2].watchdog_at_publish);
//! assert_eq!(AppliedSchedule::parse(&s.to_text(), "again").unwrap(), s);
//! ```

use std::fmt::Write as _;

/// What the plant applied after publishing a control tick's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Applied {
    /// The command answering the state of this sequence number.
    Command(u64),
    /// The safe input (no command yet, or the watchdog had tripped).
    Safe,
    /// The run's last state: no step follows it.
    End,
}

/// One control tick of an [`AppliedSchedule`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickEntry {
    /// Control tick (the state's `header.seq`).
    pub tick: u64,
    /// The state published at this tick had `watchdog_active` set.
    pub watchdog_at_publish: bool,
    /// What applied in the steps that followed.
    pub applied: Applied,
}

impl std::fmt::Display for TickEntry {
    /// The line of this entry (no newline); writing it allocates nothing.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {} ", self.tick, u8::from(self.watchdog_at_publish))?;
        match self.applied {
            Applied::Command(seq) => write!(f, "{seq}"),
            Applied::Safe => f.write_str("safe"),
            Applied::End => f.write_str("end"),
        }
    }
}

/// A bad line of a schedule file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{origin} line {line}: {message}")]
pub struct ScheduleError {
    /// File (or other origin) of the text.
    pub origin: String,
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The schedule of a whole run, entry `i` for control tick `i`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct AppliedSchedule {
    /// One entry per control tick, in tick order from 0.
    pub entries: Vec<TickEntry>,
}

impl AppliedSchedule {
    /// Parses the text form; `origin` names it in errors. Ticks must run 0, 1, 2, ... and
    /// only the last entry may be `end`.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ScheduleError> {
        let mut entries = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let err = |message: String| ScheduleError {
                origin: origin.into(),
                line: i + 1,
                message,
            };
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split_whitespace().collect();
            let [tick, watchdog, applied] = fields[..] else {
                return Err(err(format!(
                    "expected `TICK WATCHDOG APPLIED`, got {line:?}"
                )));
            };
            let tick: u64 = tick
                .parse()
                .map_err(|_| err(format!("tick {tick:?} is not a whole number")))?;
            if tick != entries.len() as u64 {
                return Err(err(format!(
                    "tick {tick} out of order (expected {})",
                    entries.len()
                )));
            }
            if entries
                .last()
                .is_some_and(|e: &TickEntry| e.applied == Applied::End)
            {
                return Err(err("an entry follows the `end` entry".into()));
            }
            let watchdog_at_publish = match watchdog {
                "0" => false,
                "1" => true,
                other => return Err(err(format!("watchdog must be 0 or 1, got {other:?}"))),
            };
            let applied = match applied {
                "safe" => Applied::Safe,
                "end" => Applied::End,
                seq => Applied::Command(seq.parse().map_err(|_| {
                    err(format!(
                        "applied must be a state sequence number, `safe` or `end`, got {seq:?}"
                    ))
                })?),
            };
            entries.push(TickEntry {
                tick,
                watchdog_at_publish,
                applied,
            });
        }
        Ok(AppliedSchedule { entries })
    }

    /// The text form ([`parse`](Self::parse) reads it back).
    pub fn to_text(&self) -> String {
        let mut out = String::with_capacity(self.entries.len() * 12);
        for e in &self.entries {
            let _ = writeln!(out, "{e}");
        }
        out
    }

    /// True when the last entry is `end` (the run reached its last state).
    pub fn complete(&self) -> bool {
        self.entries
            .last()
            .is_some_and(|e| e.applied == Applied::End)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_lines_name_the_line_and_the_problem() {
        let cases = [
            ("0 0\n", "expected `TICK WATCHDOG APPLIED`"),
            ("1 0 safe\n", "tick 1 out of order (expected 0)"),
            ("0 2 safe\n", "watchdog must be 0 or 1"),
            ("0 0 later\n", "applied must be a state sequence number"),
            ("0 0 end\n1 0 safe\n", "follows the `end` entry"),
        ];
        for (text, expected) in cases {
            let e = AppliedSchedule::parse(text, "s.txt").unwrap_err();
            assert!(e.to_string().contains(expected), "{text:?}: {e}");
            assert!(e.to_string().starts_with("s.txt line "), "{e}");
        }
    }

    #[test]
    fn complete_only_with_an_end_entry() {
        let open = AppliedSchedule::parse("0 0 safe\n1 0 0\n", "s").unwrap();
        assert!(!open.complete());
        let done = AppliedSchedule::parse("0 0 safe\n1 0 end\n", "s").unwrap();
        assert!(done.complete());
    }
}
