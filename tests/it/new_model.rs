//! `rhcd new model NAME`: the crate it writes, and what it refuses. The
//! crate's src/main.rs must be examples/kinematic_car.rs, the example built
//! with these tests, so the generated config is run here on that binary:
//! what a user's `cargo run --release -- simulate --config NAME.toml` runs.
//! (scripts/new_model.sh builds such a crate itself and times its rebuild.)

use crate::common::{repo_file, rhcd_command};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The example's binary, beside this test binary's directory.
fn example() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    dir.join("examples").join("kinematic_car")
}

/// A fresh empty directory of this test's own.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-new-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn new_model(dir: &Path, name: &str) -> Output {
    rhcd_command()
        .args(["new", "model", name, "--dir"])
        .arg(dir)
        .output()
        .unwrap()
}

/// Everything under `dir`, relative, sorted.
fn listing(dir: &Path) -> Vec<PathBuf> {
    let mut all = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                todo.push(path.clone());
            }
            all.push(path.strip_prefix(dir).unwrap().to_path_buf());
        }
    }
    all.sort();
    all
}

#[test]
fn new_model_writes_a_crate_on_this_checkout_whose_car_drives_to_its_points() {
    let dir = scratch("car");
    let out = new_model(&dir, "my_car");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("cargo run --release -- simulate --config my_car.toml"),
        "{stdout}"
    );
    let names: Vec<PathBuf> = ["my_car", "my_car/Cargo.lock", "my_car/Cargo.toml"]
        .iter()
        .chain(&["my_car/my_car.toml", "my_car/src", "my_car/src/main.rs"])
        .map(PathBuf::from)
        .collect();
    assert_eq!(listing(&dir), names, "nothing else, no temporary left");
    let root = dir.join("my_car");

    let text = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let cargo: toml::Table = toml::from_str(&text).unwrap();
    assert_eq!(cargo["package"]["name"].as_str(), Some("my_car"));
    let path = cargo["dependencies"]["rhcd"]["path"].as_str().unwrap();
    assert_eq!(Path::new(path), repo_file(""), "{text}");
    assert!(Path::new(path).join("src/lib.rs").is_file());
    let release = &cargo["profile"]["release"];
    assert_eq!(release["codegen-units"].as_integer(), Some(16), "{text}");
    assert_eq!(release["lto"].as_bool(), Some(false), "{text}");
    assert_eq!(release["incremental"].as_bool(), Some(true), "{text}");
    assert!(cargo["workspace"].is_table(), "its own root: {text}");

    // The template is the example this test binary was built with.
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    let main = read(root.join("src/main.rs"));
    assert_eq!(main, read(repo_file("examples/kinematic_car.rs")));
    assert!(
        main.contains("fn terminal_law("),
        "a car brings its own law"
    );
    let config = root.join("my_car.toml");
    assert_eq!(
        read(config.clone()),
        read(repo_file("examples/kinematic_car.toml"))
    );
    assert_eq!(read(root.join("Cargo.lock")), read(repo_file("Cargo.lock")));

    // That binary simulates the generated config: the car's point ahead
    // (la = 1 m ahead of the rear axle, the default) reaches each waypoint
    // by the end of its 6 s dwell, the plant's wheelbase 2.7 m where the
    // model believes 2.5 m. Measured: 7 mm and 15 mm off.
    let csv = dir.join("car.csv");
    let run = Command::new(example())
        .args(["simulate", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&csv)
        .output()
        .expect("the example is built with the tests");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = read(csv);
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("t,x,y,psi,v,a,delta,"), "{header}");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    for (t, (px, py)) in [(5.9, (8.0, 2.0)), (11.9, (16.0, -1.0))] {
        let r = rows.iter().find(|r| (r[0] - t).abs() < 5e-4).unwrap();
        let (ahead_x, ahead_y) = (r[1] + r[3].cos(), r[2] + r[3].sin());
        let miss = ((ahead_x - px).powi(2) + (ahead_y - py).powi(2)).sqrt();
        assert!(
            miss < 0.05,
            "at t = {t} s the car is {miss} m from ({px}, {py})"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn new_model_refuses_a_directory_that_exists_a_bad_name_or_dir_and_writes_nothing() {
    let dir = scratch("refuse");
    std::fs::create_dir(dir.join("robot")).unwrap();
    std::fs::write(dir.join("robot/keep.txt"), "mine").unwrap();
    let out = new_model(&dir, "robot");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let named = format!("{} already exists", dir.join("robot").display());
    assert!(stderr.contains(&named), "{stderr}");
    for (name, why) in [
        ("2wheels", "must start with a letter or '_'"),
        ("my robot", "only ASCII letters, digits, '_' and '-'"),
        ("../escape", "only ASCII letters, digits, '_' and '-'"),
        ("struct", "Rust keyword"),
    ] {
        let out = new_model(&dir, name);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        let said = format!("{name:?} is not a valid crate name: ");
        assert!(stderr.contains(&said) && stderr.contains(why), "{stderr}");
    }
    let missing = dir.join("robots");
    let out = new_model(&missing, "car");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let said = format!("{} is not a directory", missing.display());
    assert!(stderr.contains(&said), "{stderr}");
    let kept = [PathBuf::from("robot"), PathBuf::from("robot/keep.txt")];
    assert_eq!(listing(&dir), kept);
    assert_eq!(read_keep(&dir), "mine");
    let _ = std::fs::remove_dir_all(&dir);
}

fn read_keep(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("robot/keep.txt")).unwrap()
}

/// docs/own-model.md shows the car's fallback law as it is in the file
/// `rhcd new model` writes.
#[test]
fn the_own_model_page_shows_the_cars_fallback_law_as_the_template_has_it() {
    let page = std::fs::read_to_string(repo_file("docs/own-model.md")).unwrap();
    let example = std::fs::read_to_string(repo_file("examples/kinematic_car.rs")).unwrap();
    let start = page
        .find("```rust\n    /// The fallback law")
        .expect("the law is shown");
    let block = &page[start + "```rust\n".len()..];
    let block = &block[..block.find("```").unwrap()];
    assert!(block.contains("fn terminal_law("), "{block}");
    assert!(
        example.contains(block),
        "the page's law differs from the example's"
    );
}
