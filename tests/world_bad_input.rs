//! Bad map files to `tern world`, end to end through the binary: a problem is named with its
//! line and exits 1, and so does a file that cannot be read, as for `tern check` (docs/WORLD.md).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tern(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["--color", "never"])
        .args(args)
        .output()
        .expect("the tern binary runs")
}

fn scratch_file(name: &str, bytes: &[u8]) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("world_bad_input");
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    let path = directory.join(name);
    std::fs::write(&path, bytes).expect("a scratch file");
    path
}

fn stderr(output: &Output) -> String {
    let text = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!text.contains("panicked"), "tern panicked: {text}");
    text
}

#[test]
fn a_size_of_three_numbers_is_refused_with_its_line() {
    let map = "[building]\nname = \"x\"\nsize = [22, 10, 3]\n[robot]\nat = [1, 1]\n";
    let path = scratch_file("three-numbers.toml", map.as_bytes());
    let output = tern(&["world", "check", &path.display().to_string()]);
    let stderr = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.contains("three-numbers.toml:3: error: invalid length 3, expected two numbers"),
        "stderr: {stderr}"
    );
}

#[test]
fn a_map_that_is_not_utf8_exits_one_as_a_rule_file_does() {
    let path = scratch_file("not-utf8.toml", b"[building]\nname = \"\xff\"\n");
    let path = path.display().to_string();
    for args in [["world", "check", &path].as_slice(), &["world", "show", "--map", &path]] {
        let output = tern(args);
        let stderr = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("it is not UTF-8 text (invalid byte at offset 19)"),
            "stderr: {stderr}"
        );
    }
    let rule_file = tern(&["check", &path]);
    assert_eq!(rule_file.status.code(), Some(1), "the same code as for a rule file");
}

#[test]
fn a_device_is_refused_as_a_map() {
    let output = tern(&["world", "show", "--map", "/dev/zero"]);
    let stderr = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert!(stderr.contains("it is a character device, not a file"), "stderr: {stderr}");
}
