//! The individual figures; each is generic over the plotters backend.

use super::PlotData;
use crate::maze::Seat;
use plotters::coord::Shift;
use plotters::prelude::*;

type Res<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

const CONTEXT_COLOURS: [RGBColor; 4] =
    [RGBColor(30, 90, 220), RGBColor(140, 80, 200), RGBColor(230, 140, 40), RGBColor(210, 30, 30)];
const CONTEXT_NAMES: [&str; 4] = ["BB (both blue)", "BR", "RB", "RR (both red)"];

fn n_trials(d: &PlotData) -> usize {
    d.trials.last().map_or(1, |t| t.trial)
}

fn label(d: &PlotData) -> String {
    let runs = d.runs.len();
    format!("{} ({} run{})", d.name, runs, if runs == 1 { "" } else { "s" })
}

/// Fig. 3A-B / Fig. 5 panels 1 and 3: trial-start beliefs (mean over runs) and outcomes.
pub fn beliefs<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let panels = root.split_evenly((3, 1));
    let n = n_trials(d) as f64;
    for (seat, area) in Seat::BOTH.iter().map(|s| s.name()).enumerate() {
        let mut chart = ChartBuilder::on(&panels[seat])
            .caption(format!("{} agent: trial-start context belief — {}", area, label(d)), ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(44)
            .build_cartesian_2d(0.5..n + 0.5, 0.0..1.0)?;
        chart.configure_mesh().x_label_formatter(&|x| format!("{x:.0}")).x_desc("trial").y_desc("belief").draw()?;
        for &t in &d.changes_of_mind {
            let x = t as f64;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.3, 0.0), (x + 0.3, 1.0)],
                RGBColor(40, 170, 60).mix(0.35).filled(),
            )))?;
        }
        for c in 0..4 {
            let colour = CONTEXT_COLOURS[c];
            chart
                .draw_series(LineSeries::new(
                    d.trials.iter().map(|t| (t.trial as f64, t.prior[seat][c])),
                    colour.stroke_width(2),
                ))?
                .label(CONTEXT_NAMES[c])
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    }
    outcome_bars_on(&panels[2], d, "outcome fraction per trial")
}

fn outcome_bars_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &PlotData, title: &str) -> Res<DB> {
    let n = n_trials(d) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(44)
        .build_cartesian_2d(0.5..n + 0.5, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_label_formatter(&|x| format!("{x:.0}"))
        .x_desc("trial")
        .y_desc("fraction of runs")
        .draw()?;
    let bar = |x: f64, lo: f64, hi: f64, c: RGBColor| Rectangle::new([(x - 0.4, lo), (x + 0.4, hi)], c.filled());
    chart
        .draw_series(d.trials.iter().map(|t| bar(t.trial as f64, 0.0, t.red, RGBColor(210, 30, 30))))?
        .label("red")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], RGBColor(210, 30, 30).filled()));
    chart
        .draw_series(d.trials.iter().map(|t| bar(t.trial as f64, t.red, t.red + t.blue, RGBColor(30, 90, 220))))?
        .label("blue")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], RGBColor(30, 90, 220).filled()));
    chart
        .draw_series(d.trials.iter().map(|t| bar(t.trial as f64, t.red + t.blue, 1.0, RGBColor(40, 40, 40))))?
        .label("fail")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], RGBColor(40, 40, 40).filled()));
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    Ok(())
}

/// Fig. 4B / 6B / S6 / S7: outcome fractions per trial.
pub fn outcomes<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    outcome_bars_on(root, d, &format!("Joint outcomes per trial — {}", label(d)))
}

/// Fig. 4A / 6A / S4A: KL(white ‖ grey) of the step-2 context posteriors, trimmed mean ± 2 SEM.
pub fn kl<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let n = n_trials(d) as f64;
    let pts: Vec<(f64, f64, f64)> = d
        .trials
        .iter()
        .filter(|t| t.kl_trimmed_mean.is_finite())
        .map(|t| (t.trial as f64, t.kl_trimmed_mean, t.kl_trimmed_band))
        .collect();
    let top = pts.iter().map(|p| p.1 + p.2).fold(0.1, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Belief alignment KL(white‖grey), step 2 — {}", label(d)), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.5..n + 0.5, 0.0..top)?;
    chart.configure_mesh().x_label_formatter(&|x| format!("{x:.0}")).x_desc("trial").y_desc("KL (nats)").draw()?;
    let band: Vec<(f64, f64)> =
        pts.iter().map(|p| (p.0, p.1 + p.2)).chain(pts.iter().rev().map(|p| (p.0, (p.1 - p.2).max(0.0)))).collect();
    chart.draw_series(std::iter::once(Polygon::new(band, RGBColor(120, 120, 220).mix(0.3).filled())))?;
    chart
        .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), RGBColor(20, 20, 140).stroke_width(2)))?
        .label("trimmed mean (2.5-97.5 percentiles) ± 2 SEM")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(20, 20, 140).stroke_width(2)));
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    Ok(())
}

/// Fig. 5 panels 2, 4 / Fig. 6C / S7: fraction of runs in which each agent took a long path.
pub fn strategies<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let n = n_trials(d) as f64;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Social epistemic (long) paths per trial — {}", label(d)), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.5..n + 0.5, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_label_formatter(&|x| format!("{x:.0}"))
        .x_desc("trial")
        .y_desc("fraction of runs")
        .draw()?;
    let series = [
        ("white long (M2)", RGBColor(90, 90, 90), 0usize, false),
        ("white perimeter", RGBColor(200, 120, 0), 0, true),
        ("grey long (M2)", RGBColor(30, 150, 60), 1, false),
    ];
    for (name, colour, seat, perimeter) in series {
        chart
            .draw_series(LineSeries::new(
                d.trials.iter().map(|t| (t.trial as f64, if perimeter { t.perimeter[seat] } else { t.long[seat] })),
                colour.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    Ok(())
}

/// Distribution of the number of successful trials per run.
pub fn success_histogram<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let n = n_trials(d);
    let mut counts = vec![0usize; n + 1];
    for r in &d.runs {
        counts[r.successes.min(n)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Successful trials per run — {}", label(d)), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.5..n as f64 + 0.5, 0.0..top)?;
    chart.configure_mesh().x_desc("successes in the run").y_desc("runs").draw()?;
    chart.draw_series(counts.iter().enumerate().map(|(k, &c)| {
        Rectangle::new([(k as f64 - 0.4, 0.0), (k as f64 + 0.4, c as f64)], RGBColor(60, 120, 60).filled())
    }))?;
    Ok(())
}

/// Fig. S2 / S3 / S6 (M9): runs × trials coloured by outcome.
pub fn outcome_grid<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let n = n_trials(d) as f64;
    let runs = d.runs.len().max(1) as f64;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Outcome of every run and trial (red, blue, black = fail) — {}", label(d)), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.5..n + 0.5, 0.5..runs + 0.5)?;
    chart.configure_mesh().disable_mesh().x_desc("trial").y_desc("run").draw()?;
    chart.draw_series(d.rows.iter().map(|r| {
        let c = match r.outcome.as_str() {
            "red" => RGBColor(210, 30, 30),
            "blue" => RGBColor(30, 90, 220),
            _ => RGBColor(20, 20, 20),
        };
        let (x, y) = (r.trial as f64, r.run as f64);
        Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], c.filled())
    }))?;
    Ok(())
}

/// Fig. 7A (honest version, MODEL.md §15 row 27): the white agent's best epistemic and best
/// pragmatic G at t = 1, mean ± std over runs, per real trial.
pub fn epistemic_vs_pragmatic<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let n = n_trials(d) as f64;
    let series = [
        ("best long (epistemic) plan", RGBColor(200, 120, 0), true),
        ("best corridor (pragmatic) plan", RGBColor(30, 90, 220), false),
    ];
    let vals: Vec<f64> = d
        .trials
        .iter()
        .flat_map(|t| {
            let (a, b) = (t.white_best_long_g, t.white_best_short_g);
            [a.0 - a.1, a.0 + a.1, b.0 - b.1, b.0 + b.1]
        })
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = vals.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo - 2.0, hi + 2.0) } else { (-1.0, 0.0) };
    let mut chart = ChartBuilder::on(root)
        .caption(format!("White agent's first-step value of its best plans — {}", label(d)), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.5..n + 0.5, lo..hi)?;
    chart.configure_mesh().x_label_formatter(&|x| format!("{x:.0}")).x_desc("trial").y_desc("G = −EFE").draw()?;
    for (name, colour, long) in series {
        let pts: Vec<(f64, f64, f64)> = d
            .trials
            .iter()
            .map(|t| {
                let v = if long { t.white_best_long_g } else { t.white_best_short_g };
                (t.trial as f64, v.0, v.1)
            })
            .filter(|p| p.1.is_finite())
            .collect();
        let band: Vec<(f64, f64)> =
            pts.iter().map(|p| (p.0, p.1 + p.2)).chain(pts.iter().rev().map(|p| (p.0, p.1 - p.2))).collect();
        chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.2).filled())))?;
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    Ok(())
}

/// Fig. S1 / S5 (M6): policy values at trial 1, step 1, sorted ascending, per agent.
pub fn policy_values<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 1));
    for (area, agent) in panels.iter().zip(Seat::BOTH.map(Seat::name)) {
        let mut bars: Vec<&super::PolicyBar> = d.bars.iter().filter(|b| b.agent == agent).collect();
        bars.sort_by(|a, b| a.g.total_cmp(&b.g));
        let lo = bars.first().map_or(-1.0, |b| b.g) * 1.05;
        let labels: Vec<String> = bars.iter().map(|b| b.policy.to_string()).collect();
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{agent} agent, trial 1, t = 1: −EFE per policy (orange long, blue corridor, grey wait) — {}",
                    d.name
                ),
                ("sans-serif", 17),
            )
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..bars.len() as f64 - 0.5, lo..0.0)?;
        chart
            .configure_mesh()
            .x_labels(bars.len())
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .x_desc("policy (original number), sorted by value")
            .y_desc("G = −EFE")
            .draw()?;
        chart.draw_series(bars.iter().enumerate().map(|(i, b)| {
            let colour = match b.class.as_str() {
                "Long" => RGBColor(200, 120, 0),
                "Waits" => RGBColor(120, 120, 120),
                _ => RGBColor(30, 90, 220),
            };
            Rectangle::new([(i as f64 - 0.4, b.g), (i as f64 + 0.4, 0.0)], colour.filled())
        }))?;
    }
    Ok(())
}

/// Fig. 7B (MODEL.md §13.2): the leader's probability of a long (signalling) plan against the
/// entropy of its belief, for beliefs on both sides of a = 0.5.
pub fn signalling_sweep<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Res<DB> {
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Leader's signalling vs belief entropy (t = 1) — {}", d.name), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(50)
        .build_cartesian_2d(0.25..1.02, 0.0..1.02)?;
    chart.configure_mesh().x_desc("entropy of the leader's belief (bits)").y_desc("P(long plan)").draw()?;
    let series = [
        ("Σ softmax(G), precision 1 (authors' M8), a ≤ 0.5", 2usize, false, RGBColor(200, 120, 0)),
        ("posterior with the model's precision, a ≤ 0.5", 3, false, RGBColor(30, 90, 220)),
        ("Σ softmax(G), a > 0.5 (follower believed to go to the other goal)", 2, true, RGBColor(150, 150, 150)),
    ];
    for (name, col, other_side, colour) in series {
        let mut pts: Vec<(f64, f64)> =
            d.sweep.iter().filter(|r| (r[0] > 0.5) == other_side).map(|r| (r[1], r[col])).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
