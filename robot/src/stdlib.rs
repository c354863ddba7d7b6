//! The standard library, embedded: the rule files under `stdlib/`, by their path relative to
//! it (`find-object/propose.soar`). `robot/build.rs` lists them at build time.

/// Every file of the standard library: (path relative to `stdlib/`, text).
pub static FILES: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/stdlib_files.rs"));

/// The text of one file, by its path relative to `stdlib/`.
pub fn file(path: &str) -> Option<&'static str> {
    FILES.iter().find(|(name, _)| *name == path).map(|(_, text)| *text)
}

/// Sources a file of the standard library into a session, by its path relative to `stdlib/`;
/// `source` commands inside it are resolved in the standard library too. The session reads
/// files from disk again afterwards.
pub fn source_into(session: &mut tern_session::Session, path: &str) -> Result<(), String> {
    session.set_loader(loader());
    let result = session.source_path(std::path::Path::new(path)).map_err(|error| error.to_string());
    session.set_loader(tern_session::FileLoader);
    result
}

/// The standard library as a loader for a session: files are named `<stdlib/PATH>`.
pub fn loader() -> tern_session::EmbeddedLoader {
    tern_session::EmbeddedLoader::new("stdlib", FILES)
}
