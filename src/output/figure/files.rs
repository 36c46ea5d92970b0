//! Figure files: the folder is created as needed and each file is written whole or not at all
//! (through [`crate::output::write_atomic`], the crate's one atomic writer), with errors that
//! name the path. Temporary files that killed runs left in the folder are removed first
//! (`crate::output::remove_stale_partials`).

use std::path::Path;

use super::FigureError;

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, creating
/// the folder if needed. On any error the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    let io = |error| FigureError::Io {
        path: path.to_path_buf(),
        error,
    };
    let map = |e| match e {
        crate::output::OutputError::Io { source, .. } => io(source),
        other => io(std::io::Error::other(other.to_string())),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
        crate::output::remove_stale_partials(dir).map_err(map)?;
    }
    crate::output::write_atomic(path, bytes).map_err(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("boomsim-atomic-{}", std::process::id()));
        let path = dir.join("sub").join("a.csv");
        write_atomic(&path, b"x,y\n1,2\n").unwrap();
        write_atomic(&path, b"x\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"x\n");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.csv")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporary_files_of_dead_runs_in_the_folder_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let mut c = std::process::Command::new("true").spawn().unwrap();
        let dead = c.id();
        c.wait().unwrap();
        let stale = dir.path().join(format!(".loads_theta1.png.{dead}.partial"));
        std::fs::write(&stale, b"half").unwrap();
        write_atomic(&dir.path().join("loads_theta1.csv"), b"x\n").unwrap();
        assert!(!stale.exists());
        assert!(dir.path().join("loads_theta1.csv").exists());
    }

    #[test]
    fn a_folder_in_the_way_is_an_error_naming_the_path() {
        let dir = std::env::temp_dir().join(format!("boomsim-atomic-dir-{}", std::process::id()));
        let path = dir.join("taken");
        std::fs::create_dir_all(&path).unwrap();
        let err = write_atomic(&path, b"x").unwrap_err();
        assert!(err.to_string().contains("taken"), "{err}");
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1, "only the folder itself remains");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
