//! Recovering a record cut short (the bench SIGKILLed, the machine's disk full): read what the
//! file holds with a streaming reader up to the first damaged record, and write it again as a
//! complete MCAP with its summary, chunk and message indexes, so that a seeking reader (the
//! `mcap` CLI, Foxglove, `mcap::read::Summary`) opens it. `esail-bench recover` is built on it.
//!
//! ```
//! use esail_bench::record::recover::{is_complete, salvage, write_salvaged};
//! use esail_bench::record::{EventRecord, RecordMessage, Recorder, RecorderOptions};
//! let path = std::env::temp_dir().join(format!("recover-doc-{}.mcap", std::process::id()));
//! let mut rec = Recorder::spawn(std::fs::File::create(&path)?, RecorderOptions::lossless())?;
//! rec.record(RecordMessage::Event(EventRecord {
//!     t_s: 0.0, wall_ns: 1, kind: "start".into(), detail: String::new(),
//! }));
//! rec.finish()?;
//! let bytes = std::fs::read(&path)?;
//! std::fs::remove_file(&path)?;
//! let cut = &bytes[..bytes.len() - 60]; // the summary and footer lost
//! assert!(!is_complete(cut));
//! let salvaged = salvage(cut);
//! assert_eq!(salvaged.messages, 1);
//! let mut out = std::io::Cursor::new(Vec::new());
//! write_salvaged(&salvaged, &mut out)?;
//! assert!(is_complete(out.get_ref()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use mcap::records::{MessageHeader, Record};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// One record kept from the damaged file, in file order.
#[derive(Debug)]
enum Kept {
    Schema {
        id: u16,
        name: String,
        encoding: String,
        data: Vec<u8>,
    },
    Channel(mcap::records::Channel),
    Metadata(mcap::records::Metadata),
    Attachment(mcap::Attachment<'static>),
    Message {
        header: MessageHeader,
        data: Vec<u8>,
    },
}

/// What could be read of a record.
#[derive(Debug, Default)]
pub struct Salvaged {
    kept: Vec<Kept>,
    /// The file's `profile` and `library` (from its header).
    profile: String,
    library: String,
    /// Messages kept.
    pub messages: u64,
    /// Messages kept per topic.
    pub per_topic: BTreeMap<String, u64>,
    /// Log time of the last message kept, ns.
    pub last_log_time_ns: Option<u64>,
    /// Why reading stopped before the end of a complete file (`None`: nothing was damaged).
    pub cut: Option<String>,
}

impl Salvaged {
    /// The JSON messages of `topic`, in record order (undecodable ones skipped).
    pub fn topic_json(&self, topic: &str) -> Vec<serde_json::Value> {
        let ids: Vec<u16> = self
            .kept
            .iter()
            .filter_map(|k| match k {
                Kept::Channel(c) if c.topic == topic => Some(c.id),
                _ => None,
            })
            .collect();
        self.kept
            .iter()
            .filter_map(|k| match k {
                Kept::Message { header, data } if ids.contains(&header.channel_id) => {
                    serde_json::from_slice(data).ok()
                }
                _ => None,
            })
            .collect()
    }

    /// The `esail` metadata record (empty when it was lost).
    pub fn metadata(&self) -> BTreeMap<String, String> {
        self.kept
            .iter()
            .find_map(|k| match k {
                Kept::Metadata(m) if m.name == "esail" => Some(m.metadata.clone()),
                _ => None,
            })
            .unwrap_or_default()
    }
}

/// Whether `bytes` is a complete MCAP file (its summary and footer written).
pub fn is_complete(bytes: &[u8]) -> bool {
    matches!(mcap::read::Summary::read(bytes), Ok(Some(_)))
}

/// Everything readable in `bytes` up to the first damaged or missing record: the open chunk of
/// a killed writer (its length still the placeholder) ends the reading; the chunks closed before
/// it are whole.
pub fn salvage(bytes: &[u8]) -> Salvaged {
    let mut s = Salvaged::default();
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let reader = match mcap::read::ChunkFlattener::new_with_options(
        bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    ) {
        Ok(r) => r,
        Err(e) => {
            s.cut = Some(e.to_string());
            return s;
        }
    };
    let mut ended = false;
    for item in reader {
        let record = match item {
            Ok(r) => r,
            Err(e) => {
                s.cut = Some(e.to_string());
                return s;
            }
        };
        match record {
            Record::Header(h) => {
                s.profile = h.profile;
                s.library = h.library;
            }
            Record::Schema { header, data } => s.kept.push(Kept::Schema {
                id: header.id,
                name: header.name,
                encoding: header.encoding,
                data: data.into_owned(),
            }),
            Record::Channel(c) => {
                topics.insert(c.id, c.topic.clone());
                s.kept.push(Kept::Channel(c));
            }
            Record::Metadata(m) => s.kept.push(Kept::Metadata(m)),
            Record::Attachment { header, data, .. } => {
                s.kept.push(Kept::Attachment(mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data: Cow::Owned(data.into_owned()),
                }))
            }
            Record::Message { header, data } => {
                s.messages += 1;
                let topic = topics.get(&header.channel_id).cloned().unwrap_or_default();
                *s.per_topic.entry(topic).or_default() += 1;
                s.last_log_time_ns = Some(header.log_time);
                s.kept.push(Kept::Message {
                    header,
                    data: data.into_owned(),
                });
            }
            Record::DataEnd(_) | Record::Footer(_) => ended = true,
            _ => {}
        }
    }
    if !ended {
        s.cut = Some("the file ends before its data-end record".into());
    }
    s
}

/// Writes `salvaged` as a complete MCAP (the same schemas, channels and ids, metadata,
/// attachments and messages with their headers, in the same order; zstd chunks with indexes
/// and a summary).
pub fn write_salvaged<W: Write + Seek>(salvaged: &Salvaged, out: W) -> mcap::McapResult<()> {
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(1 << 20))
        .profile(salvaged.profile.clone())
        .library(salvaged.library.clone())
        .create(out)?;
    for k in &salvaged.kept {
        match k {
            Kept::Schema {
                id,
                name,
                encoding,
                data,
            } => {
                w.add_schema_with_id(*id, name, encoding, data)?;
            }
            Kept::Channel(c) => {
                w.add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )?;
            }
            Kept::Metadata(m) => w.write_metadata(m)?,
            Kept::Attachment(a) => w.attach(a)?,
            Kept::Message { header, data } => w.write_to_known_channel(header, data)?,
        }
    }
    w.finish()?;
    Ok(())
}
