//! Durable journals for long runs that may be interrupted.
//!
//! A run with `--out FILE` appends every finished item to `FILE.partial` as one line
//! (`index<TAB>payload`), flushed to disk before the next is reported, under a first line that
//! identifies the run's settings. Killed at any moment (even SIGKILL), at most the line being
//! written is torn; `--resume` reads the journal, drops a torn tail, computes only the missing
//! items and finally writes `FILE` atomically (temporary file, fsync, rename) and removes the
//! journal. `FILE` itself is never half-written.

use crate::common::write_atomic;
use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An open journal.
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

/// The journal's path for an output file.
pub fn journal_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".partial");
    out.with_file_name(name)
}

impl Journal {
    /// Opens the journal of `out` for a run identified by `header`. Without `resume` an existing
    /// journal is an error (it belongs to an interrupted run); with `resume` its complete
    /// entries are returned (index → payload).
    pub fn open(out: &Path, header: &str, resume: bool) -> Result<(Self, BTreeMap<usize, String>)> {
        let path = journal_path(out);
        let header_line = format!("# {header}\n");
        let exists = path.exists();
        if exists && !resume {
            bail!(
                "{} holds an interrupted run: pass --resume to continue it, or delete it to start over",
                path.display()
            );
        }
        let mut done = BTreeMap::new();
        let file = if exists {
            let mut f = OpenOptions::new()
                .read(true)
                .write(true)
                .open(&path)
                .with_context(|| format!("cannot open {}", path.display()))?;
            let mut text = Vec::new();
            f.read_to_end(&mut text)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let text = String::from_utf8_lossy(&text);
            if !text.starts_with(&header_line) {
                let found = text.lines().next().unwrap_or("");
                bail!(
                    "{} belongs to a different run ({found}); rerun with the same settings, or delete it",
                    path.display()
                );
            }
            // keep complete, well-formed lines; drop a torn tail
            let mut good = header_line.len();
            for line in text[header_line.len()..].split_inclusive('\n') {
                let Some(body) = line.strip_suffix('\n') else { break };
                let Some((idx, payload)) = body.split_once('\t') else {
                    break;
                };
                let Ok(idx) = idx.parse::<usize>() else { break };
                if payload.is_empty() {
                    break;
                }
                done.insert(idx, payload.to_string());
                good += line.len();
            }
            f.set_len(good as u64)
                .with_context(|| format!("cannot repair {}", path.display()))?;
            f.seek(SeekFrom::End(0))?;
            f.sync_all()?;
            f
        } else {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            }
            // the journal appears with its header or not at all: a run killed here leaves no
            // header-less journal that a resume would have to reject
            write_atomic(&path, header_line.as_bytes())?;
            let mut f = OpenOptions::new()
                .write(true)
                .open(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            f.seek(SeekFrom::End(0))?;
            f
        };
        Ok((
            Self {
                path,
                file: Mutex::new(file),
            },
            done,
        ))
    }

    /// Appends one finished item durably.
    pub fn record(&self, index: usize, payload: &str) -> Result<()> {
        debug_assert!(!payload.contains('\n'));
        let mut f = self.file.lock().map_err(|_| anyhow::anyhow!("journal lock poisoned"))?;
        f.write_all(format!("{index}\t{payload}\n").as_bytes())
            .and_then(|_| f.sync_data())
            .with_context(|| format!("cannot append to {}", self.path.display()))
    }

    /// Writes the complete output atomically and removes the journal.
    pub fn finish(self, out: &Path, content: &[u8]) -> Result<()> {
        write_atomic(out, content)?;
        drop(self.file);
        std::fs::remove_file(&self.path).with_context(|| format!("cannot remove {}", self.path.display()))
    }
}
