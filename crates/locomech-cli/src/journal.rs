//! Durable journals for long runs that may be interrupted.
//!
//! A run with `--out FILE` appends every finished item to `FILE.partial` as one line
//! (`index<TAB>payload`) under a first line that identifies the run's settings. Lines are
//! committed in groups: written and flushed to disk at least every [`COMMIT_INTERVAL`] (and
//! when the run finishes), so a killed run loses at most the items finished in the last
//! interval, which `--resume` recomputes. At most the line being written is torn; `--resume`
//! keeps the complete lines that its caller validates, computes only the missing items, and
//! finally writes `FILE` atomically and removes the journal. `FILE` itself is never
//! half-written.
//!
//! One run at a time: `FILE.lock` holds an exclusive advisory lock for the whole run and the
//! holder's pid, so a second run on the same `--out` is refused at once with that pid.

use crate::output::{Pending, write_atomic};
use anyhow::{Context, Result, bail};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The loss window: unsynced lines are flushed to disk at least this often.
pub const COMMIT_INTERVAL: Duration = Duration::from_millis(100);

/// The exclusive lock of one `--out` file.
struct Lock {
    path: PathBuf,
    file: File,
}

impl Lock {
    fn acquire(out: &Path) -> Result<Self> {
        let path = sibling(out, ".lock");
        // The lock file may be removed by a finishing holder between our open and our lock:
        // lock, then check that the path still names the file we hold.
        for _ in 0..16 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut pid = String::new();
                    let _ = file.read_to_string(&mut pid);
                    let pid = pid.trim();
                    bail!(
                        "{} is in use by another locomech run (pid {}); wait for it to finish",
                        out.display(),
                        if pid.is_empty() { "unknown" } else { pid }
                    );
                }
                Err(std::fs::TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("cannot lock {}", path.display()));
                }
            }
            if same_inode(&file, &path) {
                file.set_len(0)?;
                file.write_all(std::process::id().to_string().as_bytes())?;
                file.flush()?;
                return Ok(Self { path, file });
            }
        }
        bail!("cannot lock {}: it keeps being replaced", path.display())
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        // remove while still holding the lock; a waiting opener then sees a different inode
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(unix)]
fn same_inode(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_file: &File, path: &Path) -> bool {
    path.exists()
}

/// `out` with `suffix` appended to its file name.
fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(suffix);
    out.with_file_name(name)
}

/// The journal's path for an output file.
pub fn journal_path(out: &Path) -> PathBuf {
    sibling(out, ".partial")
}

struct Writer {
    file: File,
    buffer: Vec<u8>,
    last_sync: Instant,
}

impl Writer {
    fn commit(&mut self) -> std::io::Result<()> {
        if !self.buffer.is_empty() {
            self.file.write_all(&self.buffer)?;
            self.file.sync_data()?;
            self.buffer.clear();
        }
        self.last_sync = Instant::now();
        Ok(())
    }
}

/// An open journal.
pub struct Journal {
    path: PathBuf,
    writer: Mutex<Writer>,
    _lock: Lock,
}

/// The indices of the complete, valid entries of a journal being resumed.
pub type Done = std::collections::BTreeSet<usize>;

impl Journal {
    /// Opens the journal of `out` for a run identified by `header`, holding `out`'s lock.
    /// Without `resume` an existing journal is an error (it belongs to an interrupted run);
    /// with `resume` the indices of its complete entries that `valid(index, payload)` accepts
    /// are returned, and the journal is rewritten (atomically, streaming) with exactly those.
    pub fn open(
        out: &Path,
        header: &str,
        resume: bool,
        valid: &mut dyn FnMut(usize, &str) -> bool,
    ) -> Result<(Self, Done)> {
        let lock = Lock::acquire(out)?;
        let path = journal_path(out);
        let header_line = format!("# {header}\n");
        let exists = path.exists();
        if exists && !resume {
            bail!(
                "{} holds an interrupted run: pass --resume to continue it, or delete it to start over",
                path.display()
            );
        }
        let mut done = Done::new();
        if exists {
            let old = File::open(&path).with_context(|| format!("cannot read {}", path.display()))?;
            let mut r = BufReader::new(old);
            let mut line = Vec::new();
            r.read_until(b'\n', &mut line)
                .with_context(|| format!("cannot read {}", path.display()))?;
            if line != header_line.as_bytes() {
                bail!(
                    "{} belongs to a different run ({}); rerun with the same settings, or delete it",
                    path.display(),
                    crate::output::excerpt(String::from_utf8_lossy(&line).trim_end())
                );
            }
            // keep complete lines only (a torn tail has no newline); malformed, foreign or
            // duplicate lines are dropped and recomputed
            let mut kept = Pending::create(&path)?;
            kept.writer().write_all(header_line.as_bytes())?;
            loop {
                line.clear();
                if r.read_until(b'\n', &mut line)? == 0 {
                    break;
                }
                let Some(body) = line.strip_suffix(b"\n") else { break };
                let Ok(body) = std::str::from_utf8(body) else { continue };
                let Some((idx, payload)) = body.split_once('\t') else {
                    continue;
                };
                let Ok(idx) = idx.parse::<usize>() else { continue };
                if payload.is_empty() || done.contains(&idx) || !valid(idx, payload) {
                    continue;
                }
                done.insert(idx);
                kept.writer().write_all(&line)?;
            }
            kept.commit()?;
        } else {
            // the journal appears with its header or not at all
            write_atomic(&path, header_line.as_bytes())?;
        }
        let mut file = OpenOptions::new()
            .write(true)
            .open(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        file.seek(SeekFrom::End(0))?;
        Ok((
            Self {
                path,
                writer: Mutex::new(Writer {
                    file,
                    buffer: Vec::new(),
                    last_sync: Instant::now(),
                }),
                _lock: lock,
            },
            done,
        ))
    }

    /// Records one finished item; it reaches the disk within [`COMMIT_INTERVAL`].
    pub fn record(&self, index: usize, payload: &str) -> Result<()> {
        debug_assert!(!payload.contains('\n'));
        let mut w = self
            .writer
            .lock()
            .map_err(|_| anyhow::anyhow!("journal lock poisoned"))?;
        w.buffer.extend_from_slice(format!("{index}\t{payload}\n").as_bytes());
        if w.last_sync.elapsed() >= COMMIT_INTERVAL {
            w.commit()
                .with_context(|| format!("cannot append to {}", self.path.display()))?;
        }
        Ok(())
    }

    /// Flushes every recorded item to disk.
    pub fn sync(&self) -> Result<()> {
        let mut w = self
            .writer
            .lock()
            .map_err(|_| anyhow::anyhow!("journal lock poisoned"))?;
        w.commit()
            .with_context(|| format!("cannot append to {}", self.path.display()))
    }

    /// Writes the output from the journal's entries in index order (`render(writer, index,
    /// payload)` for `0..count`; the renderer writes any header with the first entry and any
    /// footer with the last), atomically, and removes the journal. Entries are read back from
    /// the journal one at a time: memory stays bounded whatever the number of items.
    pub fn finish(
        self,
        out: &Path,
        count: usize,
        render: &mut dyn FnMut(&mut dyn Write, usize, &str) -> Result<()>,
    ) -> Result<()> {
        self.sync()?;
        // index → (offset, length) of each entry's payload
        let mut at = vec![(0u64, 0u32); count];
        let mut seen = vec![false; count];
        {
            let f = File::open(&self.path).with_context(|| format!("cannot read {}", self.path.display()))?;
            let mut r = BufReader::new(f);
            let mut offset = 0u64;
            let mut line = Vec::new();
            loop {
                line.clear();
                let n = r.read_until(b'\n', &mut line)?;
                if n == 0 {
                    break;
                }
                if line.first() != Some(&b'#')
                    && let Some(tab) = line.iter().position(|b| *b == b'\t')
                    && let Ok(idx) = std::str::from_utf8(&line[..tab]).unwrap_or("").parse::<usize>()
                    && idx < count
                    && !seen[idx]
                {
                    seen[idx] = true;
                    let len = (n - tab - 2) as u32;
                    at[idx] = (offset + tab as u64 + 1, len);
                }
                offset += n as u64;
            }
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            bail!("{}: item {missing} is missing", self.path.display());
        }
        let mut pending = Pending::create(out)?;
        let mut f = File::open(&self.path)?;
        let mut payload = Vec::new();
        for (i, &(offset, len)) in at.iter().enumerate() {
            payload.resize(len as usize, 0);
            f.seek(SeekFrom::Start(offset))?;
            f.read_exact(&mut payload)?;
            let text = std::str::from_utf8(&payload).context("journal entry is not UTF-8")?;
            render(pending.writer(), i, text)?;
        }
        pending.commit()?;
        std::fs::remove_file(&self.path).with_context(|| format!("cannot remove {}", self.path.display()))
    }
}
