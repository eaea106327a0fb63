//! Everything that leaves the process: one number format, atomic file writes, output folders
//! that appear complete or not at all, `--out` path validation, and spill buffers that keep a
//! failed command's stdout empty without holding large outputs in memory.

use anyhow::{Context, Result, bail};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The longest file name most file systems accept, in bytes.
const NAME_MAX: usize = 255;

/// A number for CSV and JSON-like text: the shortest representation that reads back exactly
/// (`0.1`, `1e-300`, `2.5e21`; never a 300-digit decimal).
pub fn num(v: f64) -> String {
    let mut b = ryu::Buffer::new();
    b.format(v).to_string()
}

/// Appends [`num`] of `v` to a byte buffer.
pub fn push_num(out: &mut Vec<u8>, v: f64) {
    let mut b = ryu::Buffer::new();
    out.extend_from_slice(b.format(v).as_bytes());
}

/// A number for aligned tables: six decimals in `[10⁻³, 10⁵)`, six significant digits in
/// scientific notation outside (`1.000000e-300`).
pub fn fmt(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v:.6}")
    } else {
        format!("{v:.6e}")
    }
}

/// A user-supplied text shortened for an error message (a 10 MB bad cell is not echoed whole).
pub fn excerpt(s: &str) -> String {
    const MAX: usize = 40;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}… ({} bytes)", s.len())
    }
}

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A temporary name next to `path`, short whatever the length of `path`'s own name.
fn temp_path(path: &Path) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    parent(path).join(format!(".locomech-{}-{n}.tmp", std::process::id()))
}

fn parent(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Flushes a directory's entries to disk (so that a rename in it survives a power cut).
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    File::open(dir)?.sync_all()
}

/// Refuses to replace anything but a regular file (devices, FIFOs, sockets, folders).
fn check_replaceable(path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => bail!("{} is a folder, not a file", path.display()),
        Ok(m) if !m.is_file() => bail!(
            "{} exists and is not a regular file (a device, FIFO or socket); it will not be replaced",
            path.display()
        ),
        _ => Ok(()),
    }
}

/// Writes a file atomically: a temporary file in the same folder, flushed to disk, renamed
/// over `path`, and the folder flushed. Refuses to replace anything but a regular file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    check_replaceable(path)?;
    let tmp = temp_path(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        sync_dir(parent(path))
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("cannot write {}", path.display()));
    }
    Ok(())
}

/// A file being written in place of `path`: it appears at `path` (atomically) on
/// [`Pending::commit`], and never if dropped before.
pub struct Pending {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl Pending {
    /// Starts a file that will replace `path`.
    pub fn create(path: &Path) -> Result<Self> {
        check_replaceable(path)?;
        let tmp = temp_path(path);
        let file = File::create(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(Self {
            target: path.to_path_buf(),
            tmp,
            file: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        // present until commit consumes self
        self.file.as_mut().expect("a pending file is open until committed")
    }

    /// Flushes the file to disk and renames it into place.
    pub fn commit(mut self) -> Result<()> {
        let target = self.target.clone();
        let result = (|| -> std::io::Result<()> {
            if let Some(w) = self.file.take() {
                let f = w.into_inner().map_err(|e| e.into_error())?;
                f.sync_all()?;
            }
            std::fs::rename(&self.tmp, &self.target)?;
            sync_dir(parent(&self.target))
        })();
        result.with_context(|| format!("cannot write {}", target.display()))
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if self.file.is_some() || self.tmp.exists() {
            self.file = None;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// An output folder whose files appear together: each is written to a temporary file and all
/// are renamed into place by [`Staging::commit`]; a command that fails before leaves no file
/// behind (and a folder it created is removed if still empty).
pub struct Staging {
    dir: PathBuf,
    created: bool,
    files: Vec<Pending>,
}

impl Staging {
    /// Opens (creating if needed) an output folder.
    pub fn new(dir: &Path) -> Result<Self> {
        if dir.exists() && !dir.is_dir() {
            bail!(
                "cannot create output folder {}: it exists and is not a folder",
                dir.display()
            );
        }
        let created = !dir.exists();
        create_dir(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            created,
            files: Vec::new(),
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Stages a whole file.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let mut p = Pending::create(&self.dir.join(name))?;
        p.writer()
            .write_all(bytes)
            .with_context(|| format!("cannot write {}", self.dir.join(name).display()))?;
        self.files.push(p);
        Ok(())
    }

    /// Stages a file to be streamed into.
    pub fn create(&mut self, name: &str) -> Result<&mut BufWriter<File>> {
        self.files.push(Pending::create(&self.dir.join(name))?);
        let last = self.files.len() - 1;
        Ok(self.files[last].writer())
    }

    /// Renames every staged file into place.
    pub fn commit(mut self) -> Result<()> {
        for f in std::mem::take(&mut self.files) {
            f.commit()?;
        }
        self.created = false;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        self.files.clear();
        if self.created {
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// Creates an output folder (and its parents), with a readable error.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create output folder {}", dir.display()))
}

/// Checks an `--out FILE` path before any work: not stdout, not a folder or special file, not
/// one of the command's `inputs`, and short enough for its journal's name.
pub fn check_out_file(out: &Path, inputs: &[&Path]) -> Result<()> {
    let text = out.to_string_lossy();
    if text == "-" || text.starts_with("/dev/std") || text.starts_with("/proc/self/fd") {
        bail!(
            "--out {text}: results cannot be written to stdout through --out (its file is replaced atomically); omit --out to print to stdout"
        );
    }
    if text.ends_with('/') || out.file_name().is_none() {
        bail!("--out {text}: names a folder; give a file name");
    }
    check_replaceable(out).map_err(|e| anyhow::anyhow!("--out: {e}"))?;
    if let Some(name) = out.file_name()
        && name.len() + ".partial".len() > NAME_MAX
    {
        bail!(
            "--out {text}: the file name is {} bytes long; its journal (name.partial) must fit in {NAME_MAX}",
            name.len()
        );
    }
    for input in inputs {
        if same_file(out, input) {
            bail!(
                "--out {} is the input file {}: it would be replaced; write the results elsewhere",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Whether two paths name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// A buffer for a command's stdout that spills to an unlinked temporary file: large outputs
/// cost disk, not memory, and nothing reaches stdout unless the command succeeds
/// ([`Spill::finish`]). A killed process leaves no file (it was never linked).
pub struct Spill {
    file: BufWriter<File>,
}

impl Spill {
    /// An empty spill buffer.
    pub fn new() -> Result<Self> {
        let file = tempfile::tempfile().context("cannot create a temporary file for the output")?;
        Ok(Self {
            file: BufWriter::with_capacity(1 << 20, file),
        })
    }

    /// Copies everything to stdout.
    pub fn finish(self) -> Result<()> {
        let mut f = self.file.into_inner().map_err(|e| e.into_error())?;
        f.rewind()?;
        let mut stdout = std::io::stdout().lock();
        std::io::copy(&mut f, &mut stdout)?;
        stdout.flush()?;
        Ok(())
    }
}

impl Write for Spill {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact() {
        assert_eq!(num(1e-300), "1e-300");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(-2.5), "-2.5");
        for v in [1e-300, 0.1, -2.5, 1.0 / 3.0, 6.02e23] {
            assert_eq!(num(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(fmt(1e-300), "1.000000e-300");
    }

    #[test]
    fn excerpts_are_bounded() {
        let long = "x".repeat(10_000_000);
        assert!(excerpt(&long).len() < 100);
        assert_eq!(excerpt("abc"), "abc");
    }

    #[test]
    fn staged_files_appear_only_on_commit() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("new");
        {
            let mut s = Staging::new(&out).unwrap();
            s.write("a.csv", b"1").unwrap();
            s.create("b.csv").unwrap().write_all(b"2").unwrap();
            // dropped without commit
        }
        assert!(!out.exists(), "an uncommitted new folder is removed");
        let mut s = Staging::new(&out).unwrap();
        s.write("a.csv", b"1").unwrap();
        s.create("b.csv").unwrap().write_all(b"2").unwrap();
        s.commit().unwrap();
        let mut names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["a.csv", "b.csv"]);
    }

    #[test]
    fn out_paths_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.csv");
        std::fs::write(&input, "x").unwrap();
        assert!(check_out_file(Path::new("-"), &[]).is_err());
        assert!(check_out_file(Path::new("/dev/stdout"), &[]).is_err());
        assert!(check_out_file(Path::new("/dev/null"), &[]).is_err());
        assert!(check_out_file(dir.path(), &[]).is_err());
        assert!(check_out_file(&dir.path().join("x/"), &[]).is_err());
        assert!(check_out_file(&input, &[&input]).is_err());
        let long = dir.path().join("a".repeat(250));
        assert!(check_out_file(&long, &[]).is_err());
        assert!(check_out_file(&dir.path().join("a".repeat(240)), &[&input]).is_ok());
        assert!(write_atomic(Path::new("/dev/null"), b"x").is_err());
    }
}
