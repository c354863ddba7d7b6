//! Where `source` finds its files: on disk, or in a tree of files embedded in the program.
//!
//! A session has one [`Loader`]. `source FILE` asks it for FILE, relative to the session's
//! working directory, which is the directory of the file being sourced unless `cd` or `pushd`
//! moved it (as Soar resolves it); the loader answers with the text, the name diagnostics
//! show, and the directory the file's own commands start from. `cd`, `pushd` and `ls` ask
//! it for directories.
//! [`FileLoader`] reads the disk, the default; [`EmbeddedLoader`] reads a static list of
//! files, such as the standard library a binary carries, and names each one as program-made
//! source is named, `<stdlib/find-object/propose.soar>`, so diagnostics treat it like a file.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use crate::source::{SourceError, SourceText, read_source};

/// A file a loader found.
#[derive(Debug, Clone)]
pub struct LoadedFile {
    /// The text, and the name diagnostics show.
    pub source: SourceText,
    /// Where the relative paths of the file's own `source` commands start.
    pub directory: PathBuf,
}

/// Finds the files `source` names.
pub trait Loader: Send {
    /// The file `path` names; a relative `path` is relative to `directory`, the directory of
    /// the file that sources it (`None` for a file sourced at the top).
    fn load(&self, path: &Path, directory: Option<&Path>) -> Result<LoadedFile, SourceError>;

    /// The directory `path` names, relative to `directory` (`None`: where the loader starts),
    /// for `cd` and `pushd`; an error when it is not a directory.
    fn directory(&self, path: &Path, directory: Option<&Path>) -> Result<PathBuf, String> {
        let _ = (path, directory);
        Err("this session's files are not in directories".into())
    }

    /// The names in a directory (`None`: where the loader starts), sorted, for `ls`; a
    /// directory's name ends with `/`.
    fn list(&self, directory: Option<&Path>) -> Result<Vec<String>, String> {
        let _ = directory;
        Err("this session's files are not in directories".into())
    }

    /// A directory as `pwd` shows it.
    fn show(&self, directory: Option<&Path>) -> String {
        directory.map_or_else(|| ".".to_owned(), |d| d.display().to_string())
    }
}

/// Rule files on disk, relative paths resolved as Soar resolves them: against the directory
/// of the sourcing file, or the working directory at the top.
#[derive(Debug, Clone, Copy, Default)]
pub struct FileLoader;

impl Loader for FileLoader {
    fn load(&self, path: &Path, directory: Option<&Path>) -> Result<LoadedFile, SourceError> {
        let resolved = match directory {
            Some(directory) if path.is_relative() => directory.join(path),
            _ => path.to_path_buf(),
        };
        let source = read_source(&resolved)?;
        let directory = resolved.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(LoadedFile { source, directory })
    }

    fn directory(&self, path: &Path, directory: Option<&Path>) -> Result<PathBuf, String> {
        let resolved = match directory {
            Some(directory) if path.is_relative() => directory.join(path),
            _ => path.to_path_buf(),
        };
        match std::fs::metadata(&resolved) {
            Ok(metadata) if metadata.is_dir() => Ok(resolved),
            Ok(_) => Err(format!("`{}` is not a directory", resolved.display())),
            Err(error) => Err(format!("cannot open `{}`: {error}", resolved.display())),
        }
    }

    fn list(&self, directory: Option<&Path>) -> Result<Vec<String>, String> {
        let directory = directory.unwrap_or(Path::new("."));
        let directory = if directory.as_os_str().is_empty() { Path::new(".") } else { directory };
        let entries = std::fs::read_dir(directory)
            .map_err(|error| format!("cannot list `{}`: {error}", directory.display()))?;
        let mut names: Vec<String> = entries
            .filter_map(Result::ok)
            .map(|entry| {
                let name = entry.file_name().to_string_lossy().into_owned();
                if entry.file_type().is_ok_and(|kind| kind.is_dir()) {
                    format!("{name}/")
                } else {
                    name
                }
            })
            .collect();
        names.sort();
        Ok(names)
    }

    fn show(&self, directory: Option<&Path>) -> String {
        let directory = directory.unwrap_or(Path::new(""));
        let absolute = if directory.is_absolute() {
            directory.to_path_buf()
        } else {
            // Reading the process's directory changes nothing; the session never changes it.
            std::env::current_dir()
                .map_or_else(|_| directory.to_path_buf(), |cwd| cwd.join(directory))
        };
        normalize(&absolute).display().to_string()
    }
}

/// A path with `.` and `a/..` taken out, as `pwd` shows it.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other),
        }
    }
    out
}

/// Rule files embedded in the program: a static list of (path relative to the tree's root,
/// text) pairs and the root's name. A file is named `<ROOT/PATH>` in diagnostics, and paths
/// are resolved inside the tree (`..` may not leave it); an absolute path names no file.
#[derive(Debug, Clone)]
pub struct EmbeddedLoader {
    root: &'static str,
    files: HashMap<&'static str, &'static str>,
}

impl EmbeddedLoader {
    /// A loader for `files` under the root named `root` (such as `stdlib`).
    pub fn new(root: &'static str, files: &'static [(&'static str, &'static str)]) -> Self {
        EmbeddedLoader { root, files: files.iter().copied().collect() }
    }

    /// The root's name.
    pub fn root(&self) -> &'static str {
        self.root
    }

    /// The text of the file at `path` (relative to the root, `/`-separated), if embedded.
    pub fn file(&self, path: &str) -> Option<&'static str> {
        self.files.get(path).copied()
    }

    fn missing(&self, path: &Path) -> SourceError {
        SourceError::NotEmbedded { root: self.root.to_owned(), path: path.to_path_buf() }
    }
}

impl Loader for EmbeddedLoader {
    fn load(&self, path: &Path, directory: Option<&Path>) -> Result<LoadedFile, SourceError> {
        let joined = match directory {
            Some(directory) => directory.join(path),
            None => path.to_path_buf(),
        };
        let key = tree_path(&joined).ok_or_else(|| self.missing(path))?;
        let Some(text) = self.file(&key) else {
            let prefix = format!("{key}/");
            if self.files.keys().any(|name| name.starts_with(&prefix)) {
                let path = PathBuf::from(format!("<{}/{key}>", self.root));
                return Err(SourceError::Directory { path });
            }
            return Err(self.missing(path));
        };
        let name = format!("<{}/{key}>", self.root);
        let directory = Path::new(&key).parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(LoadedFile { source: SourceText { name, text: text.to_owned() }, directory })
    }

    fn directory(&self, path: &Path, directory: Option<&Path>) -> Result<PathBuf, String> {
        let joined = directory.map_or_else(|| path.to_path_buf(), |d| d.join(path));
        let missing = || format!("{} has no directory `{}`", self.root, joined.display());
        let Some(key) = tree_path(&joined) else {
            // The root itself (`.`, or `a/..`).
            return if joined.is_relative() { Ok(PathBuf::new()) } else { Err(missing()) };
        };
        let prefix = format!("{key}/");
        if self.files.keys().any(|name| name.starts_with(&prefix)) {
            Ok(PathBuf::from(key))
        } else {
            Err(missing())
        }
    }

    fn list(&self, directory: Option<&Path>) -> Result<Vec<String>, String> {
        let prefix = match directory.and_then(tree_path) {
            Some(key) => format!("{key}/"),
            None => String::new(),
        };
        let mut names: Vec<String> = self
            .files
            .keys()
            .filter_map(|name| name.strip_prefix(&prefix))
            .map(|rest| match rest.split_once('/') {
                Some((folder, _)) => format!("{folder}/"),
                None => rest.to_owned(),
            })
            .collect();
        names.sort();
        names.dedup();
        Ok(names)
    }

    fn show(&self, directory: Option<&Path>) -> String {
        match directory.and_then(tree_path) {
            Some(key) => format!("<{}/{key}>", self.root),
            None => format!("<{}>", self.root),
        }
    }
}

/// A relative path as a key of the tree, `/`-separated, with `.` and `..` taken out; `None`
/// when it is absolute or climbs out of the root.
fn tree_path(path: &Path) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    for component in path.components() {
        match component {
            Component::Normal(part) => parts.push(part.to_str()?),
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    (!parts.is_empty()).then(|| parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::*;

    static TREE: &[(&str, &str)] = &[
        ("robot.soar", "source find-object/load.soar\n"),
        ("find-object/load.soar", "source propose.soar\n"),
        ("find-object/propose.soar", "sp {a (state <s>) --> (<s> ^a 1)}\n"),
        ("common/settings.soar", "sp {b (state <s>) --> (<s> ^b 1)}\n"),
    ];

    fn load(path: &str, directory: Option<&str>) -> Result<LoadedFile, SourceError> {
        EmbeddedLoader::new("stdlib", TREE).load(Path::new(path), directory.map(Path::new))
    }

    #[test]
    fn embedded_files_are_named_by_root_and_path() {
        let file = load("find-object/load.soar", None).expect("embedded");
        assert_eq!(file.source.name, "<stdlib/find-object/load.soar>");
        assert_eq!(file.directory, Path::new("find-object"));
        let top = load("robot.soar", None).expect("embedded");
        assert_eq!(top.directory, Path::new(""));
    }

    #[test]
    fn relative_paths_resolve_inside_the_tree() {
        let file = load("propose.soar", Some("find-object")).expect("embedded");
        assert_eq!(file.source.name, "<stdlib/find-object/propose.soar>");
        let file = load("../common/./settings.soar", Some("find-object")).expect("embedded");
        assert_eq!(file.source.name, "<stdlib/common/settings.soar>");
    }

    #[test]
    fn what_is_not_in_the_tree_is_an_error() {
        let message = |path, directory| load(path, directory).map(|_| ()).unwrap_err().to_string();
        assert_eq!(
            message("nope.soar", Some("find-object")),
            "cannot read `nope.soar`: stdlib has no such file"
        );
        assert_eq!(
            message("../../robot.soar", Some("find-object")),
            "cannot read `../../robot.soar`: stdlib has no such file"
        );
        assert_eq!(
            message("/robot.soar", None),
            "cannot read `/robot.soar`: stdlib has no such file"
        );
        assert_eq!(
            message("find-object", None),
            "cannot read `<stdlib/find-object>`: it is a directory"
        );
    }
}
