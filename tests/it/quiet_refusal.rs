//! `rhcd run` refusing its config says nothing but the one error line: no
//! info line before it, for a κ the paper's design cannot meet and for one
//! a named model's cannot.

use crate::common::*;

/// `rhcd run` on `text` (written to a scratch file): (exit code, stderr).
fn run_on(name: &str, text: &str) -> (Option<i32>, String) {
    let dir = std::env::temp_dir().join(format!("rhcd-quiet-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("c.toml");
    std::fs::write(&path, text).unwrap();
    let out = rhcd(&["run", "--config", path.to_str().unwrap(), "--duration", "1"]);
    let _ = std::fs::remove_dir_all(dir);
    (out.status.code(), String::from_utf8(out.stderr).unwrap())
}

#[test]
fn a_kappa_out_of_range_is_the_only_line_run_prints() {
    let paper = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    assert!(paper.contains("kappa = 0.1"));
    let cartpole = std::fs::read_to_string(repo_file("config/cartpole.toml")).unwrap();
    let matrix = "kind = \"matrix\"\np = [1e3, 1e3, 1e-2, 1e-2]";
    assert!(cartpole.contains(matrix), "config/cartpole.toml's terminal");
    for (name, text) in [
        ("paper", paper.replace("kappa = 0.1", "kappa = 0.9")),
        (
            "cartpole",
            cartpole.replace(matrix, "kind = \"chen_allgower\"\nkappa = 1e6"),
        ),
    ] {
        let (code, stderr) = run_on(name, &text);
        assert_eq!(code, Some(78), "{name}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
        assert!(
            stderr.starts_with("rhcd: config error: ") && stderr.contains("ocp.terminal.kappa"),
            "{name}: {stderr}"
        );
    }
}
