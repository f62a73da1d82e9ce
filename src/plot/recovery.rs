//! The recovery figure (`fit-recovery`): per parameter, the estimate and its 95% interval
//! against the true value of each simulated participant, on the parameter's search scale,
//! with the identity line and the recovery statistics in the caption.

use super::register_font;
use crate::error::PlotError;
use crate::fit::{stats, FitParam, RecoveryRow, Scale};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

type Res<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[RecoveryRow], p: FitParam) -> Res<DB> {
    root.fill(&WHITE)?;
    let s = p.scale();
    // Axes in log2 for log-scale parameters (ticks at powers of two), else the search scale.
    let axis = move |v: f64| if s == Scale::Log { v.log2() } else { s.to_search(v) };
    let value_at = move |x: f64| if s == Scale::Log { x.exp2() } else { s.from_search(x) };
    let mine: Vec<&RecoveryRow> = rows.iter().filter(|r| r.param == p).collect();
    let (lo, hi) = (axis(p.range().0), axis(p.range().1));
    let st = stats(rows, p);
    let caption = format!(
        "{}: {} participants, r = {:.3}, bias {:+.3} ({:?} scale), 95% coverage {:.0}%",
        p.name(),
        st.n,
        st.correlation,
        st.bias,
        s,
        100.0 * st.coverage
    );
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(lo..hi, lo..hi)?;
    let value = move |x: &f64| {
        let v = value_at(*x);
        if v >= 10.0 {
            format!("{v:.0}")
        } else {
            format!("{v:.2}")
        }
    };
    chart
        .configure_mesh()
        .x_label_formatter(&value)
        .y_label_formatter(&value)
        .x_desc(format!("true {}", p.name()))
        .y_desc(format!("estimated {} (95% interval)", p.name()))
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(vec![(lo, lo), (hi, hi)], BLACK.mix(0.5).stroke_width(1))))?;
    for r in &mine {
        let (x, y) = (axis(r.truth), axis(r.estimate));
        let colour = if r.covered() { RGBColor(30, 90, 220) } else { RGBColor(210, 30, 30) };
        let (a, b) = (axis(r.ci95.0), axis(r.ci95.1));
        chart.draw_series(std::iter::once(PathElement::new(vec![(x, a), (x, b)], colour.mix(0.45).stroke_width(1))))?;
        chart.draw_series(std::iter::once(Circle::new((x, y), 3, colour.filled())))?;
    }
    Ok(())
}

/// Writes `recovery_PARAM.svg` and `.png` into `out` for every parameter of `rows`.
pub fn recovery_figures(rows: &[RecoveryRow], params: &[FitParam], out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_font()?;
    let mut written = Vec::new();
    let err =
        |file: &Path, e: &dyn std::fmt::Display| PlotError::Draw { file: file.to_path_buf(), message: e.to_string() };
    for &p in params {
        let svg = out.join(format!("recovery_{}.svg", p.name()));
        {
            let root = SVGBackend::new(&svg, (760, 700)).into_drawing_area();
            draw(&root, rows, p).map_err(|e| err(&svg, &e))?;
            root.present().map_err(|e| err(&svg, &e))?;
        }
        let png = svg.with_extension("png");
        {
            let root = BitMapBackend::new(&png, (760, 700)).into_drawing_area();
            draw(&root, rows, p).map_err(|e| err(&png, &e))?;
            root.present().map_err(|e| err(&png, &e))?;
        }
        written.push(svg);
        written.push(png);
    }
    Ok(written)
}
