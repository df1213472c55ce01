//! `rhcd plot --config` on the cart-pole's record: the SVG names the time
//! axis, each panel's unit and the config, and draws the input bounds where
//! the panel's own tick labels put ±80 N; a record of another model and a
//! picture format rhcd does not write are each one error line.

use crate::common::{repo_file, rhcd};
use crate::daemon::RT_LOCK;

/// A `<text>` element of the SVG: its anchor point, its attributes and the
/// text (plotters writes the text on its own line).
struct Text {
    x: f64,
    y: f64,
    attributes: String,
    text: String,
}

/// The number in attribute `name="…"` of `attributes`.
fn attribute(attributes: &str, name: &str) -> Option<f64> {
    let start = attributes.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = start + attributes[start..].find('"')?;
    attributes[start..end].parse().ok()
}

fn texts(svg: &str) -> Vec<Text> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|t| {
            let (attributes, rest) = t.split_once('>')?;
            let (text, _) = rest.split_once("</text>")?;
            Some(Text {
                x: attribute(&format!(" {attributes}"), "x")?,
                y: attribute(&format!(" {attributes}"), "y")?,
                attributes: attributes.to_string(),
                text: text.trim().to_string(),
            })
        })
        .collect()
}

/// The y of every polyline drawn in `stroke`, whose points are all at one y.
fn horizontal_lines(svg: &str, stroke: &str) -> Vec<f64> {
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{stroke}\"")))
        .filter_map(|l| {
            let points = l.split("points=\"").nth(1)?.split('"').next()?;
            let ys: Vec<f64> = points
                .split_whitespace()
                .map(|p| p.split(',').nth(1).unwrap().parse().unwrap())
                .collect();
            ys.windows(2).all(|w| w[0] == w[1]).then(|| ys[0])
        })
        .collect()
}

#[test]
fn the_cartpoles_picture_names_its_units_and_draws_its_bounds_where_its_ticks_say() {
    // A whole simulation in a child process: not beside a timed daemon test.
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-plot-labels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("record.csv");
    let config = repo_file("config/cartpole.toml");
    let config = config.to_str().unwrap();
    let out = rhcd(&[
        "simulate",
        "--config",
        config,
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The extension is read in any case.
    let svg_path = dir.join("record.SVG");
    let svg_arg = svg_path.to_str().unwrap();
    let args = [
        "plot",
        "--config",
        config,
        csv.to_str().unwrap(),
        "--out",
        svg_arg,
    ];
    let out = rhcd(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let texts = texts(&svg);
    let has = |s: &str| texts.iter().any(|t| t.text == s);
    // The title is the config's name, not the record's or the config's path.
    assert!(has("cartpole"), "no title");
    assert!(!svg.contains("record.csv"));
    assert!(has("t (s)"));
    // The units of `rhcd models`: "states p (m), theta (rad), v (m/s),
    // omega (rad/s)", "inputs F (N)"; and what theta = 0 is.
    for label in ["p (m)", "theta (rad)", "v (m/s)", "omega (rad/s)", "F (N)"] {
        assert!(has(label), "no panel labelled {label}");
    }
    assert!(texts.iter().any(|t| t.text.contains("theta = 0 upright")));
    // config/cartpole.toml: input_min = [-80.0], input_max = [80.0].
    assert!(has("control.input_min = -80") && has("control.input_max = 80"));
    // The F panel's own tick labels (right-aligned at their tick, left of
    // its axis, below its rotated label's row) give its mapping of newtons
    // to pixels; the bound lines (their colour, dashed: many segments) lie
    // at -80 and 80 by it.
    let f = texts.iter().find(|t| t.text == "F (N)").unwrap();
    let ticks: Vec<(f64, f64)> = texts
        .iter()
        .filter(|t| t.attributes.contains("text-anchor=\"end\""))
        .filter(|t| t.x > f.x && t.x < f.x + 80.0 && (t.y - f.y).abs() < 130.0)
        .filter_map(|t| Some((t.text.parse::<f64>().ok()?, t.y)))
        .collect();
    assert!(ticks.len() >= 3, "{} ticks on the F panel", ticks.len());
    let (v0, y0) = ticks[0];
    let (v1, y1) = ticks[ticks.len() - 1];
    let pixel = |v: f64| y0 + (v - v0) * (y1 - y0) / (v1 - v0);
    for &(v, y) in &ticks {
        assert!((pixel(v) - y).abs() <= 1.0, "ticks not linear: {ticks:?}");
    }
    let lines = horizontal_lines(&svg, "#E67800");
    assert!(lines.len() >= 10, "{} bound segments", lines.len());
    for y in &lines {
        let near = |v: f64| (pixel(v) - y).abs() <= 1.5;
        assert!(near(80.0) || near(-80.0), "a bound line at y = {y}");
    }
    for v in [80.0, -80.0] {
        assert!(
            lines.iter().any(|y| (pixel(v) - y).abs() <= 1.5),
            "no line at {v}"
        );
    }
    // The set point p is regulated to, on p's panel (red, dashed).
    assert!(has("set point (r_x)"));
    assert!(horizontal_lines(&svg, "#FF0000").len() >= 10);

    let out = rhcd(&[
        "plot",
        "--config",
        config,
        csv.to_str().unwrap(),
        "--out",
        "x.gif",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err,
        "rhcd: x.gif: cannot write .gif; the picture is written as .png or .svg\n"
    );
    assert!(!std::path::Path::new("x.gif").exists());

    let unicycle = repo_file("config/unicycle.toml");
    let args = [
        "plot",
        "--config",
        unicycle.to_str().unwrap(),
        csv.to_str().unwrap(),
    ];
    let out = rhcd(&args);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("has no column x1, a state of model double_integrator: it was made with another config than unicycle"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
