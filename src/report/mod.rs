//! Reports of finished runs and solves: the paper's figures ([`write_figures`]),
//! `figures`' cost table ([`cost_table`]), `simulate`'s summary
//! ([`simulation_summary`]), `solve`'s ([`SolveSummary`]) and the picture
//! of a recorded run ([`plot_record`]).

mod axes;
mod figures;
mod plot;
mod plot_labels;
mod record;
mod solve;
mod text;

pub use plot::{PlotError, plot_record};
pub use plot_labels::PlotConfig;
pub use record::{MAX_RECORD_BYTES, Record};

pub use figures::{FigureError, figure_paths, figure_states, write_figures};
pub use solve::SolveSummary;
pub use text::{TAIL_SECONDS, cost_table, simulation_summary};

/// Registers the font every picture's text is drawn with (DejaVu Sans,
/// compiled in), once: a PNG needs glyphs and an SVG's layout their sizes,
/// and neither may depend on the fonts a machine happens to have.
fn fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for style in [
            plotters::style::FontStyle::Normal,
            plotters::style::FontStyle::Bold,
        ] {
            plotters::style::register_font("sans-serif", style, dejavu::sans::regular())
                .unwrap_or_else(|_| unreachable!("DejaVu Sans is a valid font"));
        }
    });
}
