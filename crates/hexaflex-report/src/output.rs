//! Writing results, safely: the rules every output follows, in one place.
//!
//! * **Atomic.** A file is written to a temporary sibling (`.hexaflex-*` in the same
//!   directory) and renamed over its target when complete, so that a failed or interrupted run
//!   never leaves a half-written file; several files that belong together ([`FileSet`]) are
//!   all written before any is renamed, so that a full disk leaves none of them.
//! * **Only regular files are replaced.** A target that exists must be a regular file (or a
//!   symbolic link to one, whose file is then replaced and the link kept): a FIFO, a device, a
//!   directory or a link to anything else is refused ([`check_target`]), so that `--out
//!   /dev/null` or a link to `/proc/self/fd/1` never becomes a regular file.
//! * **Interruptible.** Each temporary is registered with [`crate::interrupt`] while it
//!   exists, so SIGINT and SIGTERM remove it.
//! * **Finite.** [`json`] refuses a result holding NaN or an infinity (see [`hexaflex::finite`]).
//! * **Terminal-safe.** Text for a terminal goes through [`terminal_safe`]: control characters
//!   and bidirectional overrides, which could come from a model's text, are shown escaped.

use std::borrow::Cow;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Serialize;

use crate::interrupt::{self, Registered};

/// Where a target will be written: the path itself, or the regular file a symbolic link at
/// that path points to. Refuses anything else that exists there.
pub fn check_target(path: &Path) -> Result<PathBuf> {
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(e) => return Err(e).with_context(|| format!("cannot write {}", path.display())),
        Ok(m) => m,
    };
    let kind = meta.file_type();
    if kind.is_file() {
        return Ok(path.to_path_buf());
    }
    if kind.is_symlink() {
        let resolved = std::fs::canonicalize(path);
        if let Ok(target) = &resolved
            && target.is_file()
            && std::fs::symlink_metadata(target).is_ok_and(|m| m.file_type().is_file())
        {
            return Ok(target.clone());
        }
        bail!(
            "cannot write {}: it is a symbolic link to something that is not a regular file (refusing to replace it)",
            path.display()
        );
    }
    bail!(
        "cannot write {}: it is {}, not a regular file (refusing to replace it)",
        path.display(),
        describe(&kind)
    )
}

/// What a non-regular file is, for a message.
fn describe(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a directory"
    } else {
        "a special file"
    }
}

/// A temporary file beside `path` (already checked), registered for removal on interruption:
/// an ordinary file's permissions (tempfile's default, 0600, is for secrets).
fn temporary_beside(path: &Path) -> Result<(tempfile::NamedTempFile, Registered)> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".hexaflex-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let tmp = builder
        .tempfile_in(dir)
        .with_context(|| format!("cannot write {}", path.display()))?;
    let registered = interrupt::register(tmp.path());
    Ok((tmp, registered))
}

/// Moves a complete temporary onto `target`.
fn persist(tmp: tempfile::NamedTempFile, target: &Path, shown: &Path) -> Result<()> {
    tmp.persist(target)
        .map_err(|e| e.error)
        .with_context(|| format!("cannot write {}", shown.display()))?;
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut set = FileSet::default();
    set.add(path, bytes)?;
    set.commit()
}

/// Serialises a result as pretty JSON with a final newline, refusing non-finite numbers.
pub fn json<T: Serialize + ?Sized>(value: &T) -> Result<String> {
    hexaflex::finite::check(value)?;
    Ok(serde_json::to_string_pretty(value)? + "\n")
}

/// Prints `text` on stdout (a closed pipe is not an error), or writes it atomically to `out`.
pub fn emit(out: Option<&Path>, text: &str) -> Result<()> {
    match out {
        Some(path) => write_atomically(path, text.as_bytes()),
        None => {
            let text = terminal_safe(text);
            let mut stdout = std::io::stdout().lock();
            match stdout
                .write_all(text.as_bytes())
                .and_then(|()| stdout.flush())
            {
                // The reader went away (`| head`): nothing more to say, and no panic.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
                r => r.context("cannot write to stdout"),
            }
        }
    }
}

/// Whether a character must not reach a terminal as it is: a control character other than
/// newline and tab (escape sequences start with ESC or the C1 CSI), or a bidirectional
/// override or isolate (which reorders what is displayed).
fn unsafe_char(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t')
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with every [`unsafe_char`] written as `\uXXXX`, a form that is also a valid escape
/// inside a JSON string (where serde_json has already escaped the C0 controls).
pub fn terminal_safe(text: &str) -> Cow<'_, str> {
    if !text.chars().any(unsafe_char) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if unsafe_char(c) {
            out.push_str(&format!("\\u{:04x}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// Files written together: each is staged in a temporary beside its target by
/// [`FileSet::add`], and [`FileSet::commit`] renames them all into place only once every one
/// was written. Dropped uncommitted (an error, a full disk), the temporaries are removed and
/// no target is touched.
#[derive(Default)]
pub struct FileSet {
    staged: Vec<Staged>,
}

struct Staged {
    path: PathBuf,
    target: PathBuf,
    tmp: tempfile::NamedTempFile,
    _registered: Registered,
}

impl FileSet {
    /// Stages `bytes` for `path`.
    pub fn add(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        if self.staged.iter().any(|s| s.path == path) {
            bail!("cannot write {} twice in one output", path.display());
        }
        let target = check_target(path)?;
        let (mut tmp, registered) = temporary_beside(&target)?;
        tmp.write_all(bytes)
            .and_then(|()| tmp.flush())
            .with_context(|| format!("cannot write {}", path.display()))?;
        self.staged.push(Staged {
            path: path.to_path_buf(),
            target,
            tmp,
            _registered: registered,
        });
        Ok(())
    }

    /// Renames every staged file into place.
    pub fn commit(self) -> Result<()> {
        for s in self.staged {
            persist(s.tmp, &s.target, &s.path)?;
        }
        Ok(())
    }
}

/// A file streamed to disk that appears at its path only on [`AtomicFile::commit`] (for outputs
/// too large to hold in memory, such as every Monte Carlo sample); dropped uncommitted or
/// interrupted, the temporary file is removed.
pub struct AtomicFile {
    path: PathBuf,
    target: PathBuf,
    writer: BufWriter<tempfile::NamedTempFile>,
    _registered: Registered,
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let target = check_target(path)?;
        let (tmp, registered) = temporary_beside(&target)?;
        Ok(Self {
            path: path.to_path_buf(),
            target,
            writer: BufWriter::with_capacity(1 << 20, tmp),
            _registered: registered,
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<tempfile::NamedTempFile> {
        &mut self.writer
    }

    /// Flushes and moves the file into place.
    pub fn commit(self) -> Result<()> {
        let tmp = self
            .writer
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        persist(tmp, &self.target, &self.path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminal_text_is_escaped_and_json_stays_json() {
        assert_eq!(terminal_safe("a\tb\nc"), "a\tb\nc");
        assert_eq!(terminal_safe("x\x1b[31my\u{9b}z"), "x\\u001b[31my\\u009bz");
        assert_eq!(terminal_safe("\u{202e}abc"), "\\u202eabc");
        // Inside a JSON string the escaped form reads back as the original character.
        let text = serde_json::to_string("a\u{9b}\u{202e}b").unwrap();
        let back: String = serde_json::from_str(&terminal_safe(&text)).unwrap();
        assert_eq!(back, "a\u{9b}\u{202e}b");
    }

    #[test]
    fn special_files_are_refused_and_links_to_files_are_followed() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.txt");
        std::fs::write(&file, "old").unwrap();
        assert_eq!(check_target(&file).unwrap(), file);
        assert!(
            check_target(dir.path())
                .unwrap_err()
                .to_string()
                .contains("a directory")
        );
        #[cfg(unix)]
        {
            let e = check_target(Path::new("/dev/null"))
                .unwrap_err()
                .to_string();
            assert!(e.contains("character device"), "{e}");
            let link = dir.path().join("link.txt");
            std::os::unix::fs::symlink(&file, &link).unwrap();
            write_atomically(&link, b"new").unwrap();
            assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
            assert_eq!(std::fs::read_to_string(&file).unwrap(), "new");
            let dangling = dir.path().join("to-dev");
            std::os::unix::fs::symlink("/dev/null", &dangling).unwrap();
            assert!(write_atomically(&dangling, b"x").is_err());
        }
    }

    #[test]
    fn a_file_set_writes_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut set = FileSet::default();
        set.add(&dir.path().join("a.npy"), b"a").unwrap();
        // The second target cannot be staged (its directory does not exist).
        assert!(set.add(&dir.path().join("no/b.npy"), b"b").is_err());
        drop(set);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let mut set = FileSet::default();
        set.add(&dir.path().join("a.npy"), b"a").unwrap();
        set.add(&dir.path().join("b.npy"), b"b").unwrap();
        set.commit().unwrap();
        let mut names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["a.npy", "b.npy"]);
    }
}
