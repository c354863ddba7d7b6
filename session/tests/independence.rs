//! The session serves every front end, so it depends on none: no command-line parser, no
//! line editor, no terminal signal handling. (Its `clippy.toml` keeps its code off the
//! process's standard streams.)

/// The crates a front end brings, which the session's manifest must not name.
const FRONT_END_CRATES: [&str; 4] = ["clap", "rustyline", "ctrlc", "indicatif"];

#[test]
fn the_manifest_names_no_front_end_crate() {
    let manifest = include_str!("../Cargo.toml");
    for line in manifest.lines().map(str::trim).filter(|line| !line.starts_with('#')) {
        let name = line.split(['.', '=', ' ']).next().unwrap_or_default();
        assert!(!FRONT_END_CRATES.contains(&name), "session/Cargo.toml depends on `{name}`");
    }
}
