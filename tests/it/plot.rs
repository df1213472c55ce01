//! `rhcd plot` on a record `simulate` wrote: a PNG decoded back (its size,
//! the path's and the set points' colours, glyphs in the title) and an SVG
//! with the panels' text; a bad extension or record is one error line.

use crate::common::{repo_file, rhcd};
use crate::daemon::RT_LOCK;
use std::path::Path;

/// Pixels of exactly this colour.
fn count(rgb: &[u8], colour: [u8; 3]) -> usize {
    rgb.chunks_exact(3).filter(|p| *p == colour).count()
}

fn simulate_into(dir: &Path) -> std::path::PathBuf {
    let csv = dir.join("run.csv");
    let config = repo_file("config/unicycle.toml");
    let out = rhcd(&[
        "simulate",
        "--config",
        config.to_str().unwrap(),
        "--duration",
        "6",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    csv
}

#[test]
fn plot_draws_a_record_as_png_and_svg() {
    // Whole simulations in a child process: not beside a timed daemon test.
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = simulate_into(&dir);

    let png = dir.join("run.png");
    let out = rhcd(&[
        "plot",
        csv.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("wrote"));
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1400, 900));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let rgb = &buf[..info.buffer_size()];
    let total = rgb.len() / 3;
    // Mostly white paper, a blue path and blue time series, red crosses at
    // the set points (config/unicycle.toml has waypoints), and dark glyphs
    // in the title band (the compiled-in font drew text).
    assert!(count(rgb, [255, 255, 255]) > total / 2);
    assert!(
        count(rgb, [0, 0, 255]) > 2000,
        "{} blue",
        count(rgb, [0, 0, 255])
    );
    assert!(
        count(rgb, [255, 0, 0]) > 50,
        "{} red",
        count(rgb, [255, 0, 0])
    );
    let title_band = &rgb[..1400 * 40 * 3];
    let dark = title_band
        .chunks_exact(3)
        .filter(|p| p.iter().all(|&c| c < 100))
        .count();
    assert!(dark > 100, "{dark} dark pixels in the title band");

    let svg_path = dir.join("run.svg");
    let out = rhcd(&["plot", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&svg_path)
        .expect("the default output is the record's name with .svg");
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("path of (x1, x3)"));
    assert!(svg.contains("set points"));
    // The SVG backend writes each text on a line of its own.
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    for column in ["x2", "x4", "theta", "F"] {
        assert!(texts.contains(&column), "no panel for {column}");
    }
    // Without --config: the record's names, its file as the title, and
    // the time axis named all the same.
    assert!(texts.contains(&"run.csv") && texts.contains(&"t (s)"));
    assert!(svg.matches("<polyline").count() >= 5);

    let out = rhcd(&["plot", csv.to_str().unwrap(), "--out", "run.jpg"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("run.jpg: cannot write .jpg; the picture is written as .png or .svg"),
        "{err}"
    );
    assert!(!Path::new("run.jpg").exists());

    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t,x\n0,1\n0.1,oops\n").unwrap();
    let out = rhcd(&[
        "plot",
        bad.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.csv:3: \"oops\" is not a number"));
    std::fs::remove_dir_all(&dir).unwrap();
}
