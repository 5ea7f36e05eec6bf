//! The MCAP recorder: a thread fed by a bounded channel, so the loop that receives samples never
//! waits on compression or disk.
//!
//! Messages cross the channel in batches of up to [`BATCH_MESSAGES`] (a batch also leaves once
//! its first message is [`BATCH_MAX_AGE`] old, at the next [`Recorder::record`] or
//! [`Recorder::flush_stale`]): one wake-up of the recorder thread per batch instead of one per
//! message, which at lockstep's tens of thousands of messages per second on a 2-core machine
//! took a core's worth of context switches from the plant, estimator and controller.
//!
//! In lockstep the recorder is *lossless*: a full channel makes the sender wait (which in turn
//! holds the plant, exactly as a slow bench subscriber would). In realtime it is *lossy*: a full
//! channel drops the message and counts it. Messages are JSON with a JSON schema per channel,
//! in zstd-compressed chunks; `log_time` is the simulated time (so a viewer's timeline is the
//! simulation's) and `publish_time` the sample's CLOCK_MONOTONIC publish time.
//!
//! **What a kill loses.** The open chunk lives in the recorder's memory and half in the file (its
//! length a placeholder until it closes), so the recorder closes and flushes a chunk to the
//! kernel as soon as it holds [`FLUSH_BYTES`] of messages or spans [`FLUSH_SIM_NS`] of
//! simulated time. A SIGKILL of the bench then loses at most that open chunk, plus the messages
//! still queued for this thread or batched in the caller's (at most [`BATCH_MESSAGES`], at most
//! [`BATCH_MAX_AGE`] of wall time); everything before it is in the file (no fsync: the page cache
//! survives the process, not the machine), and [`recover`] rewrites it into a complete MCAP.
//!
//! ```
//! use esail_bench::record::{EventRecord, RecordMessage, Recorder, RecorderOptions};
//! let file = std::io::Cursor::new(Vec::new());
//! let mut rec = Recorder::spawn(file, RecorderOptions::lossless()).unwrap();
//! rec.record(RecordMessage::Event(EventRecord {
//!     t_s: 0.0, wall_ns: 1, kind: "start".into(), detail: String::new(),
//! }));
//! let summary = rec.finish().unwrap();
//! assert_eq!(summary.messages, 1);
//! ```

mod messages;
pub mod recover;

pub use messages::{
    Checkpoint, CommandRecord, EstimateRecord, EventRecord, HubRecord, RecordMessage, StateRecord,
    TOPICS, TimingRecord, WindowValues, schemas,
};

/// The open chunk is closed and flushed to the file once its messages reach this many bytes
/// (uncompressed JSON).
pub const FLUSH_BYTES: usize = 64 << 10;
/// ...or once its messages span this much simulated time (MCAP log time), ns.
pub const FLUSH_SIM_NS: u64 = 1_000_000_000;
/// Messages handed to the recorder thread at once.
pub const BATCH_MESSAGES: usize = 64;
/// A batch is handed over once its first message is this old (wall time), full or not.
pub const BATCH_MAX_AGE: std::time::Duration = std::time::Duration::from_millis(20);

use crossbeam_channel::{Receiver, Sender, TrySendError, bounded};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::thread::JoinHandle;
use std::time::Instant;

/// Errors of the recorder.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The MCAP writer failed (disk full, IO error).
    #[error("MCAP writer: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A message could not be encoded.
    #[error("encoding a {topic} message: {source}")]
    Encode {
        /// The topic.
        topic: &'static str,
        /// The JSON error.
        #[source]
        source: serde_json::Error,
    },
    /// The recorder thread panicked.
    #[error("the recorder thread panicked")]
    Panicked,
}

/// How the recorder behaves.
#[derive(Debug, Clone)]
pub struct RecorderOptions {
    /// Channel capacity, messages (default 4096; rounded up to whole batches).
    pub capacity: usize,
    /// Wait when the channel is full (lockstep) instead of dropping (realtime).
    pub lossless: bool,
    /// Metadata record `esail` (scenario name, prefix, mode...).
    pub metadata: BTreeMap<String, String>,
    /// Close and flush the open chunk at this many bytes of messages (default [`FLUSH_BYTES`]).
    pub flush_bytes: usize,
    /// ...or when its messages span this much simulated time, ns (default [`FLUSH_SIM_NS`]).
    pub flush_sim_ns: u64,
}

impl RecorderOptions {
    /// Lossless, 4096 messages, no metadata.
    pub fn lossless() -> Self {
        RecorderOptions {
            capacity: 4096,
            lossless: true,
            metadata: BTreeMap::new(),
            flush_bytes: FLUSH_BYTES,
            flush_sim_ns: FLUSH_SIM_NS,
        }
    }
}

/// What the recorder wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordSummary {
    /// Messages written.
    pub messages: u64,
    /// Messages dropped because the channel was full (realtime only).
    pub dropped: u64,
}

/// What the recorder thread is handed: a batch of messages, or a file to attach (MCAP
/// attachment).
enum Item {
    Messages(Vec<RecordMessage>),
    Attachment(mcap::Attachment<'static>),
}

/// Handle of a running recorder.
pub struct Recorder {
    tx: Option<Sender<Item>>,
    handle: Option<JoinHandle<Result<u64, RecordError>>>,
    lossless: bool,
    dropped: u64,
    /// Messages not yet handed to the thread, and when the first of them was queued.
    batch: Vec<RecordMessage>,
    batch_since: Instant,
}

impl Recorder {
    /// Start the recorder thread writing to `writer` (the header, schemas and channels are
    /// written before this returns).
    pub fn spawn<W: Write + Seek + Send + 'static>(
        writer: W,
        options: RecorderOptions,
    ) -> Result<Recorder, RecordError> {
        let mut mcap = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            // The write loop closes the chunks itself (FLUSH_BYTES, FLUSH_SIM_NS).
            .chunk_size(None)
            .profile("")
            .library("esail-bench")
            .create(writer)?;
        let mut channels = [0u16; TOPICS.len()];
        for (i, (name, schema)) in schemas().into_iter().enumerate() {
            let data = serde_json::to_vec(&schema).map_err(|source| RecordError::Encode {
                topic: TOPICS[i],
                source,
            })?;
            let schema_id = mcap.add_schema(name, "jsonschema", &data)?;
            channels[i] = mcap.add_channel(schema_id, TOPICS[i], "json", &BTreeMap::new())?;
        }
        mcap.write_metadata(&mcap::records::Metadata {
            name: "esail".into(),
            metadata: options.metadata.clone(),
        })?;
        // The record's identity (what ran, with which files) is on disk before any message.
        mcap.flush()?;
        let (tx, rx) = bounded(options.capacity.div_ceil(BATCH_MESSAGES).max(1));
        let flush = (options.flush_bytes, options.flush_sim_ns);
        let handle = std::thread::Builder::new()
            .name("esail-recorder".into())
            .spawn(move || write_loop(mcap, channels, flush, rx))
            .expect("spawning a thread");
        Ok(Recorder {
            tx: Some(tx),
            handle: Some(handle),
            lossless: options.lossless,
            dropped: 0,
            batch: Vec::with_capacity(BATCH_MESSAGES),
            batch_since: Instant::now(),
        })
    }

    /// Queue one message (handed over with its batch: waits when lossless and the channel is
    /// full; drops and counts the batch when lossy and full).
    pub fn record(&mut self, msg: RecordMessage) {
        if self.batch.is_empty() {
            self.batch_since = Instant::now();
        }
        self.batch.push(msg);
        if self.batch.len() >= BATCH_MESSAGES || self.batch_since.elapsed() >= BATCH_MAX_AGE {
            self.hand_over();
        }
    }

    /// Hands the batch over if its first message is [`BATCH_MAX_AGE`] old (the receive loop
    /// calls it between samples, so a slow run's messages do not wait for a full batch).
    pub fn flush_stale(&mut self) {
        if !self.batch.is_empty() && self.batch_since.elapsed() >= BATCH_MAX_AGE {
            self.hand_over();
        }
    }

    /// Hands the open batch to the thread.
    fn hand_over(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH_MESSAGES));
        let Some(tx) = &self.tx else { return };
        let n = batch.len() as u64;
        if self.lossless {
            // A send fails only if the thread ended (an IO error): finish() reports it.
            let _ = tx.send(Item::Messages(batch));
        } else if let Err(TrySendError::Full(_)) = tx.try_send(Item::Messages(batch)) {
            self.dropped += n;
        }
    }

    /// Attach a file (`name`, `media_type`, its bytes) to the record: the scenario, sail and
    /// law texts and the applied-command schedule a replay reads (docs/replay.md). Never
    /// dropped (waits when the channel is full).
    pub fn attach(&mut self, name: &str, media_type: &str, data: Vec<u8>) {
        // The messages recorded before it stay before it in the file.
        self.hand_over();
        let Some(tx) = &self.tx else { return };
        let _ = tx.send(Item::Attachment(mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: media_type.into(),
            data: data.into(),
        }));
    }

    /// Messages dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Write the remaining messages, the summary and the footer.
    pub fn finish(mut self) -> Result<RecordSummary, RecordError> {
        self.hand_over();
        self.tx = None;
        let handle = self.handle.take().expect("finish is called once");
        let messages = handle.join().map_err(|_| RecordError::Panicked)??;
        Ok(RecordSummary {
            messages,
            dropped: self.dropped,
        })
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Finalize the file even on an early return of the caller.
        self.hand_over();
        self.tx = None;
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

fn write_loop<W: Write + Seek>(
    mut mcap: mcap::Writer<W>,
    channels: [u16; TOPICS.len()],
    (flush_bytes, flush_sim_ns): (usize, u64),
    rx: Receiver<Item>,
) -> Result<u64, RecordError> {
    let mut sequence = [0u32; TOPICS.len()];
    let mut buf = Vec::with_capacity(16 << 10);
    let mut written = 0;
    let mut result = Ok(());
    // The open chunk: bytes of its messages and the log time of its first.
    let mut chunk_bytes = 0usize;
    let mut chunk_start_ns: Option<u64> = None;
    // The messages of each batch in order; an attachment as an `Err` between them.
    let messages = rx.iter().flat_map(|item| {
        let (batch, attachment) = match item {
            Item::Messages(batch) => (batch, None),
            Item::Attachment(a) => (Vec::new(), Some(Err(a))),
        };
        batch.into_iter().map(Ok).chain(attachment)
    });
    for item in messages {
        let msg = match item {
            Ok(msg) => msg,
            Err(a) => {
                // An attachment closes the open chunk: flush both to the file.
                if let Err(e) = mcap.attach(&a).and_then(|()| mcap.flush()) {
                    result = Err(e.into());
                    break;
                }
                chunk_bytes = 0;
                chunk_start_ns = None;
                continue;
            }
        };
        let topic = msg.topic_index();
        buf.clear();
        if let Err(source) = msg.write_json(&mut buf) {
            result = Err(RecordError::Encode {
                topic: TOPICS[topic],
                source,
            });
            break;
        }
        let (log_time, publish_time) = msg.times_ns();
        let header = mcap::records::MessageHeader {
            channel_id: channels[topic],
            sequence: sequence[topic],
            log_time,
            publish_time,
        };
        sequence[topic] = sequence[topic].wrapping_add(1);
        if let Err(e) = mcap.write_to_known_channel(&header, &buf) {
            result = Err(e.into());
            break;
        }
        written += 1;
        chunk_bytes += buf.len();
        let start = *chunk_start_ns.get_or_insert(log_time);
        if chunk_bytes >= flush_bytes || log_time.saturating_sub(start) >= flush_sim_ns {
            // Close the chunk (its length and index written) and hand it to the kernel.
            if let Err(e) = mcap.flush() {
                result = Err(e.into());
                break;
            }
            chunk_bytes = 0;
            chunk_start_ns = None;
        }
    }
    // Finish even after an error, so what was written stays readable.
    let finished = mcap.finish();
    result?;
    finished?;
    Ok(written)
}

#[cfg(test)]
mod tests;
