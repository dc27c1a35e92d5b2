//! Files written atomically: a temporary file or directory beside the
//! target, renamed when complete, so a failed export leaves no partial
//! file or directory; PNG stills through them.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A file could not be written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
    /// GIF encoding failed.
    #[error("{path}: GIF encoding failed: {message}")]
    Gif {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
    /// A PDF could not be made.
    #[error("PDF conversion failed: {0}")]
    Pdf(String),
}

pub(crate) fn io_error(path: &Path, e: impl std::fmt::Display) -> ExportError {
    ExportError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Temporary names handed out so far in this process: with the process id
/// it makes every temporary name unique, so two writes of one target (two
/// threads, or an export started before the last one finished) never share
/// a temporary file.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A hidden name beside `target` that no other write uses:
/// `.NAME.PID.N.part`.
fn temp_beside(target: &Path) -> Result<PathBuf, ExportError> {
    let name = target
        .file_name()
        .ok_or_else(|| io_error(target, "not a file name"))?
        .to_string_lossy();
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    Ok(target.with_file_name(format!(".{name}.{}.{n}.part", std::process::id())))
}

/// `bytes` into `path` through [`AtomicFile`]: the file appears complete
/// or not at all.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    let (file, mut f) = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| ExportError::Io {
        path: path.display().to_string(),
        message: format!("cannot write the file: {e}"),
    })?;
    drop(f);
    file.commit()
}

/// A file being written under a temporary name; [`AtomicFile::commit`]
/// renames it into place, dropping it without commit deletes it.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    committed: bool,
}

impl AtomicFile {
    /// Starts writing `target` (its directory must exist). The temporary
    /// file is new (`create_new`): a name in use is never truncated.
    pub fn create(target: &Path) -> Result<(AtomicFile, File), ExportError> {
        let temp = temp_beside(target)?;
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| io_error(target, format!("cannot create the file: {e}")))?;
        Ok((
            AtomicFile {
                target: target.to_path_buf(),
                temp,
                committed: false,
            },
            file,
        ))
    }

    /// The temporary file's path.
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// Moves the finished file into place. Its data reach the disk first
    /// (`sync_all`): the rename may otherwise reach the disk before the
    /// data, and a crash soon after leave the target name on an empty or
    /// partial file.
    pub fn commit(mut self) -> Result<(), ExportError> {
        File::options()
            .write(true)
            .open(&self.temp)
            .and_then(|f| f.sync_all())
            .map_err(|e| io_error(&self.target, format!("cannot flush the file to disk: {e}")))?;
        std::fs::rename(&self.temp, &self.target).map_err(|e| {
            io_error(
                &self.target,
                format!("cannot move the finished file into place: {e}"),
            )
        })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// A directory being filled under a temporary name beside its target;
/// [`AtomicDir::commit`] renames it into place, dropping it without commit
/// deletes it with everything in it.
///
/// An existing target is replaced only if every entry in it is a file whose
/// name `ours` accepts (what an earlier export of the same kind wrote):
/// anything else in it is somebody else's, and it is refused before
/// anything is written. A failed export therefore leaves no new directory,
/// and an existing one as it was.
#[derive(Debug)]
pub struct AtomicDir {
    target: PathBuf,
    temp: PathBuf,
    ours: fn(&str) -> bool,
    committed: bool,
}

/// Checks that `target` may be written as a directory of files `ours`
/// accepts: its parent exists, and it is absent or holds only such files.
pub fn check_replaceable_dir(target: &Path, ours: fn(&str) -> bool) -> Result<(), ExportError> {
    if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(io_error(
            target,
            format!("the directory {} does not exist", parent.display()),
        ));
    }
    let meta = match std::fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io_error(target, e)),
    };
    if !meta.is_dir() {
        return Err(io_error(target, "exists and is not a directory"));
    }
    let entries = std::fs::read_dir(target).map_err(|e| io_error(target, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| io_error(target, e))?;
        let name = entry.file_name();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if !(is_file && name.to_str().is_some_and(ours)) {
            return Err(io_error(
                target,
                format!(
                    "exists and holds {}, which an export did not write: it is left alone; remove it or choose another directory",
                    name.to_string_lossy()
                ),
            ));
        }
    }
    Ok(())
}

impl AtomicDir {
    /// Starts filling `target` (see [`check_replaceable_dir`]).
    pub fn create(target: &Path, ours: fn(&str) -> bool) -> Result<AtomicDir, ExportError> {
        check_replaceable_dir(target, ours)?;
        let temp = temp_beside(target)?;
        std::fs::create_dir(&temp)
            .map_err(|e| io_error(target, format!("cannot create the directory: {e}")))?;
        Ok(AtomicDir {
            target: target.to_path_buf(),
            temp,
            ours,
            committed: false,
        })
    }

    /// The temporary directory to write into.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// Moves the finished directory into place, replacing an earlier
    /// export's directory there (checked again: it may have changed since
    /// [`AtomicDir::create`]). The old one is moved aside first and
    /// deleted last, so the target name always holds a complete directory
    /// (for an instant none at all).
    pub fn commit(mut self) -> Result<(), ExportError> {
        let place = |e: std::io::Error| {
            io_error(
                &self.target,
                format!("cannot move the finished directory into place: {e}"),
            )
        };
        if std::fs::symlink_metadata(&self.target).is_err() {
            std::fs::rename(&self.temp, &self.target).map_err(place)?;
        } else {
            check_replaceable_dir(&self.target, self.ours)?;
            let old = temp_beside(&self.target)?;
            std::fs::rename(&self.target, &old).map_err(place)?;
            if let Err(e) = std::fs::rename(&self.temp, &self.target) {
                // Put the old one back: the export failed, the target stays.
                let _ = std::fs::rename(&old, &self.target);
                return Err(place(e));
            }
            let _ = std::fs::remove_dir_all(&old);
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.temp);
        }
    }
}

/// Writes an RGBA8 image (straight alpha) as a PNG, atomically.
pub fn write_png(path: &Path, rgba: &[u8], size: [u32; 2]) -> Result<(), ExportError> {
    let (guard, file) = AtomicFile::create(path)?;
    let mut writer = BufWriter::new(file);
    image::write_buffer_with_format(
        &mut writer,
        rgba,
        size[0],
        size[1],
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )
    .map_err(|e| io_error(path, e))?;
    writer.flush().map_err(|e| io_error(path, e))?;
    drop(writer);
    guard.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_writes_of_one_target_never_share_a_temporary_file() {
        let dir = std::env::temp_dir().join(format!("handarm-atomic2-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("x.png");
        let (a, mut fa) = AtomicFile::create(&path).expect("first");
        let (b, mut fb) = AtomicFile::create(&path).expect("second, while the first is open");
        assert_ne!(a.temp_path(), b.temp_path());
        // With one shared temporary file the second write would land in
        // the first's file, and the first commit would publish it.
        fa.write_all(b"first, longer").expect("write");
        fb.write_all(b"second").expect("write");
        drop((fa, fb));
        a.commit().expect("commit");
        assert_eq!(std::fs::read(&path).expect("read"), b"first, longer");
        b.commit().expect("commit");
        assert_eq!(std::fs::read(&path).expect("read"), b"second");
        // From threads at once: every temporary name is distinct.
        let names: Vec<PathBuf> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| s.spawn(|| temp_beside(&path).expect("name")))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("thread"))
                .collect()
        });
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
        assert_eq!(
            std::fs::read_dir(&dir).expect("dir").count(),
            1,
            "only the target is left"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    fn is_frame(name: &str) -> bool {
        name.starts_with("f") && name.ends_with(".png")
    }

    #[test]
    fn directories_appear_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("handarm-atomicdir-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let target = dir.join("frames");
        let entries = || {
            let mut v: Vec<String> = std::fs::read_dir(&dir)
                .expect("dir")
                .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        };
        // Dropped before commit: nothing is left, not even the temporary.
        {
            let d = AtomicDir::create(&target, is_frame).expect("create");
            write_png(&d.path().join("f0.png"), &[0u8; 4], [1, 1]).expect("png");
        }
        assert!(entries().is_empty(), "{:?}", entries());
        // Committed: the target holds what was written.
        let d = AtomicDir::create(&target, is_frame).expect("create");
        for k in 0..3 {
            write_png(&d.path().join(format!("f{k}.png")), &[0u8; 4], [1, 1]).expect("png");
        }
        d.commit().expect("commit");
        assert_eq!(entries(), ["frames"]);
        assert_eq!(std::fs::read_dir(&target).expect("frames").count(), 3);
        // An earlier export is replaced whole: no stale frame survives.
        let d = AtomicDir::create(&target, is_frame).expect("create");
        write_png(&d.path().join("f9.png"), &[0u8; 4], [1, 1]).expect("png");
        d.commit().expect("commit");
        assert_eq!(entries(), ["frames"]);
        assert!(target.join("f9.png").exists() && !target.join("f0.png").exists());
        // Somebody else's file: refused before anything is written, kept.
        std::fs::write(target.join("notes.txt"), "mine").expect("write");
        let e = AtomicDir::create(&target, is_frame).expect_err("not ours");
        assert!(e.to_string().contains("notes.txt"), "{e}");
        assert_eq!(entries(), ["frames"]);
        assert_eq!(std::fs::read_dir(&target).expect("frames").count(), 2);
        // A missing parent is an error, not a directory tree created.
        let e = AtomicDir::create(&dir.join("no/such"), is_frame).expect_err("no parent");
        assert!(e.to_string().contains("does not exist"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
