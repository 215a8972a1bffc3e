//! Files written whole or not at all: a preset, a screenshot, a recording's frame.

use std::io::{self, Write as _};
use std::path::Path;

/// Tries at a fresh temporary name before giving up (a name already there is never
/// opened).
const TEMP_TRIES: u32 = 4;

/// Writes `bytes` to `path` atomically: into a new temporary file beside it (of a name no
/// one can guess, made with `create_new`, so that no file or link already there is
/// opened or followed), flushed to disk, renamed over `path`, and the folder flushed so
/// that the rename itself survives a crash. A crash or a full disk part-way leaves what
/// was at `path` whole; on an error the temporary file is removed. A link at `path` is
/// replaced, not written through.
///
/// # Errors
/// The file system's, or `InvalidInput` for a path with no file name.
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    use std::hash::BuildHasher;
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
    let mut last = None;
    for attempt in 0..TEMP_TRIES {
        let salt = std::collections::hash_map::RandomState::new().hash_one(attempt);
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.{salt:016x}.tmp", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let mut file = match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(file) => file,
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                last = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        let written = file
            .write_all(bytes)
            .and_then(|()| file.sync_all())
            .and_then(|()| std::fs::rename(&temp, path));
        if let Err(e) = written {
            let _ = std::fs::remove_file(&temp);
            return Err(e);
        }
        // The rename is in the folder's entries: flush them too (where a folder can be
        // opened as a file, as on Unix).
        if let Some(folder) = folder
            && let Ok(dir) = std::fs::File::open(folder)
        {
            let _ = dir.sync_all();
        }
        return Ok(());
    }
    Err(last.unwrap_or_else(|| io::Error::other("no temporary name was free")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(test: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("grass-write-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a folder");
        dir
    }

    #[test]
    fn a_file_is_replaced_whole_and_no_temporary_is_left() {
        let dir = folder("whole");
        let path = dir.join("a.ron");
        write_file_atomically(&path, b"first").expect("written");
        write_file_atomically(&path, b"second").expect("written");
        assert_eq!(std::fs::read(&path).expect("read"), b"second");
        let left: Vec<_> = std::fs::read_dir(&dir).expect("listed").collect();
        assert_eq!(left.len(), 1, "only the file: {left:?}");
        // No file name: refused, nothing written.
        let error = write_file_atomically(Path::new("/"), b"x").expect_err("no name");
        assert_eq!(error.kind(), io::ErrorKind::InvalidInput);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn a_link_at_the_path_is_replaced_and_its_target_left_as_it_was() {
        let dir = folder("link");
        let victim = dir.join("victim");
        std::fs::write(&victim, b"keep me").expect("written");
        let path = dir.join("preset.ron");
        std::os::unix::fs::symlink(&victim, &path).expect("a link");
        write_file_atomically(&path, b"new").expect("written");
        assert_eq!(std::fs::read(&victim).expect("read"), b"keep me");
        assert_eq!(std::fs::read(&path).expect("read"), b"new");
        assert!(
            !std::fs::symlink_metadata(&path)
                .expect("there")
                .is_symlink()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
