//! The journal `DIR/journal.jsonl`: one JSON line per finished point, appended, flushed and
//! fsynced as the point completes, so that an interruption (even `kill -9` or a power cut
//! after the sync) loses at most the points still running.
//!
//! Line 1 is a header naming the sweep hash and the shard; every further line is a
//! [`PointRecord`] holding the point's rows exactly as they are written to results.csv (strings,
//! so the resumed output is byte-identical). Reading ignores a last line without its newline
//! (a write cut short) and truncates the file back to the last complete line before appending.

use super::evaluate::PointRecord;
use super::shard::Shard;
use crate::error::InputError;
use crate::error::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const JOURNAL_FORMAT: &str = "uavsim-sweep-journal";
pub const JOURNAL_FILE: &str = "journal.jsonl";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    pub sweep_hash: String,
    pub shard: Shard,
}

impl Header {
    pub fn new(sweep_hash: &str, shard: Shard) -> Header {
        Header {
            format: JOURNAL_FORMAT.into(),
            sweep_hash: sweep_hash.into(),
            shard,
        }
    }
}

/// What a journal file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Contents {
    pub header: Option<Header>,
    /// Finished points by index.
    pub points: BTreeMap<usize, PointRecord>,
    /// Length in bytes of the complete lines (a cut-short last line lies beyond it).
    pub complete_len: u64,
}

/// Parse a journal's bytes. A complete line that is not valid is an error (the journal is
/// damaged); an incomplete last line is ignored.
pub fn parse(bytes: &[u8], origin: &str) -> Result<Contents, InputError> {
    let mut contents = Contents {
        header: None,
        points: BTreeMap::new(),
        complete_len: 0,
    };
    let mut pos = 0usize;
    let mut line_no = 0usize;
    while let Some(nl) = bytes[pos..].iter().position(|&b| b == b'\n') {
        let line = &bytes[pos..pos + nl];
        line_no += 1;
        let bad = |what: &str| {
            InputError::new(
                origin,
                format!("line {line_no}"),
                String::from_utf8_lossy(&line[..line.len().min(80)]).into_owned(),
                format!("{what}; the journal is damaged: remove it (and rerun without --resume) or restore it"),
            )
        };
        if line_no == 1 {
            let h: Header =
                serde_json::from_slice(line).map_err(|_| bad("not a sweep journal header"))?;
            if h.format != JOURNAL_FORMAT {
                return Err(bad("not a sweep journal header"));
            }
            contents.header = Some(h);
        } else {
            let rec: PointRecord =
                serde_json::from_slice(line).map_err(|_| bad("not a journaled point"))?;
            contents.points.entry(rec.point).or_insert(rec);
        }
        pos += nl + 1;
        contents.complete_len = pos as u64;
    }
    Ok(contents)
}

/// An open journal, appending.
pub struct Journal {
    file: File,
    path: PathBuf,
}

impl Journal {
    /// Start a new journal at `path` (which must not hold one), writing the header.
    pub fn create(path: &Path, header: &Header) -> Result<Journal> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut j = Journal {
            file,
            path: path.to_path_buf(),
        };
        j.append_line(&serde_json::to_string(header)?)?;
        Ok(j)
    }

    /// Open the journal at `path` to resume: check it is this sweep's and shard's, drop a
    /// cut-short last line, and return the finished points. A missing or empty journal starts
    /// a new one.
    pub fn resume(path: &Path, header: &Header) -> Result<(Journal, BTreeMap<usize, PointRecord>)> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        let origin = path.display().to_string();
        let contents = parse(&bytes, &origin)?;
        let Some(found) = contents.header else {
            return Ok((Journal::create(path, header)?, BTreeMap::new()));
        };
        if found.sweep_hash != header.sweep_hash {
            return Err(InputError::new(
                &origin,
                "sweep_hash",
                &found.sweep_hash,
                format!(
                    "the journal belongs to another sweep (this one has hash {}: the sweep file, its base mission or uavsim changed); choose another --out or remove the directory",
                    header.sweep_hash
                ),
            )
            .into());
        }
        if found.shard != header.shard {
            return Err(InputError::new(
                &origin,
                "shard",
                found.shard.to_string(),
                format!(
                    "the journal is of shard {}, not {}; resume with the same --shard",
                    found.shard, header.shard
                ),
            )
            .into());
        }
        if let Some(p) = contents.points.keys().find(|&&p| !header.shard.contains(p)) {
            return Err(InputError::new(
                &origin,
                "point",
                p.to_string(),
                format!("is not a point of shard {}", header.shard),
            )
            .into());
        }
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        file.set_len(contents.complete_len)?;
        file.sync_all()?;
        drop(file);
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok((
            Journal {
                file,
                path: path.to_path_buf(),
            },
            contents.points,
        ))
    }

    fn append_line(&mut self, line: &str) -> Result<()> {
        let mut buf = Vec::with_capacity(line.len() + 1);
        buf.extend_from_slice(line.as_bytes());
        buf.push(b'\n');
        self.file
            .write_all(&buf)
            .and_then(|_| self.file.flush())
            .and_then(|_| self.file.sync_data())
            .with_context(|| format!("appending to {}", self.path.display()))
    }

    /// Append a finished point, flushed and synced to disk before returning.
    pub fn append(&mut self, record: &PointRecord) -> Result<()> {
        self.append_line(&serde_json::to_string(record)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(p: usize) -> PointRecord {
        PointRecord {
            point: p,
            rows: vec![vec![
                p.to_string(),
                "0.1".into(),
                "a, \"quoted\"\ncell".into(),
            ]],
            timings: vec![vec![p.to_string(), "FUJ".into(), "0.5".into()]],
        }
    }

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("uavsim-journal-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn resume_ignores_a_cut_short_last_line_and_appends_cleanly() {
        let dir = tmpdir("cut");
        let path = dir.join(JOURNAL_FILE);
        let h = Header::new("abc", Shard::WHOLE);
        let mut j = Journal::create(&path, &h).unwrap();
        j.append(&rec(0)).unwrap();
        j.append(&rec(2)).unwrap();
        drop(j);
        // A write cut short: half of a third record, no newline.
        let full = serde_json::to_string(&rec(1)).unwrap();
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(&full.as_bytes()[..full.len() / 2]).unwrap();
        drop(f);

        let (mut j, done) = Journal::resume(&path, &h).unwrap();
        assert_eq!(done.keys().copied().collect::<Vec<_>>(), vec![0, 2]);
        assert_eq!(done[&0], rec(0));
        j.append(&rec(1)).unwrap();
        drop(j);
        let c = parse(&std::fs::read(&path).unwrap(), "j").unwrap();
        assert_eq!(c.points.len(), 3);
        assert_eq!(c.points[&1], rec(1));
        assert_eq!(c.complete_len, std::fs::metadata(&path).unwrap().len());
    }

    #[test]
    fn resume_refuses_another_sweep_or_shard_and_damage() {
        let dir = tmpdir("refuse");
        let path = dir.join(JOURNAL_FILE);
        let h = Header::new("abc", Shard { index: 1, count: 2 });
        let mut j = Journal::create(&path, &h).unwrap();
        j.append(&rec(1)).unwrap();
        drop(j);
        let e = Journal::resume(&path, &Header::new("xyz", h.shard))
            .err()
            .unwrap();
        assert!(e.to_string().contains("another sweep"), "{e}");
        let e = Journal::resume(&path, &Header::new("abc", Shard::WHOLE))
            .err()
            .unwrap();
        assert!(e.to_string().contains("shard"), "{e}");
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"garbage\n").unwrap();
        drop(f);
        let e = Journal::resume(&path, &h).err().unwrap();
        assert!(e.to_string().contains("line 3"), "{e}");
    }
}
