//! `clusterflex timeline`: arguments, the progress bar and the files; the work is in
//! `clusterflex::timeline`.

use crate::{check_out, failed, print_out, write_out, ControlArg, VariantArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use clusterflex::timeline::varying::{
    run_varying, varying_files, varying_json, varying_table, VaryingRequest, DEFAULT_SLICE_STEP,
};
use clusterflex::timeline::{
    run_timeline, slice_times, timeline_files, timeline_json, timeline_table, TimelineRequest,
};
use std::cmp::Ordering;
use std::path::PathBuf;

/// Default number of evenly spaced slices.
const DEFAULT_SLICES: usize = 21;

#[derive(Args)]
pub(crate) struct TimelineArgs {
    /// Vehicle description with a [timeline] (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    #[command(flatten)]
    pub(crate) variant: VariantArgs,
    /// Attitude control: PD (margins computed at every slice), or open loop.
    #[arg(long, value_enum, default_value_t = ControlArg::Pd)]
    pub(crate) control: ControlArg,
    /// Slices evenly spaced from the timeline's first to its last time, every event time added
    /// (default 21).
    #[arg(long, conflicts_with = "times")]
    slices: Option<usize>,
    /// Flight times, s, increasing, comma-separated (e.g. 0,65,171.9,172,250).
    #[arg(long, value_delimiter = ',')]
    times: Option<Vec<f64>>,
    /// Output directory: report.html, report.md, modes.csv, slices.csv, slosh.csv, poles.csv,
    /// shapes.csv, timeline.json, figures/.
    #[arg(long)]
    out: PathBuf,
    /// Replace the contents of an existing non-empty --out directory.
    #[arg(long)]
    force: bool,
    /// Print the result as JSON on stdout instead of the table.
    #[arg(long)]
    json: bool,
}

pub(crate) fn timeline(args: &TimelineArgs) -> Result<()> {
    check_out(&args.out, args.force)?;
    if args.variant.structure.time.is_some() {
        bail!("timeline takes --slices N or --times t1,t2,…, not --time");
    }
    let (vehicle, options) = args.variant.load(&args.vehicle, args.control)?;
    let Some(timeline) = vehicle.timeline.as_ref() else {
        bail!(
            "{}: the file has no [timeline] (docs/timeline.md)",
            args.vehicle.display()
        );
    };
    let times = match &args.times {
        Some(times) => {
            if let Some(pair) = times
                .windows(2)
                .find(|p| p[1].partial_cmp(&p[0]) != Some(Ordering::Greater))
            {
                bail!("--times must increase: {} comes after {}", pair[1], pair[0]);
            }
            times.clone()
        }
        None => slice_times(&vehicle, timeline, args.slices.unwrap_or(DEFAULT_SLICES)),
    };
    let request = TimelineRequest {
        options,
        criteria: Default::default(),
        times,
    };
    let bar = indicatif::ProgressBar::new(request.times.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} slices {elapsed}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("timeline {}", vehicle.name));
    let progress = |done: usize, _total: usize| bar.set_position(done as u64);
    let run = run_timeline(&vehicle, &request, &progress)
        .with_context(|| failed(&args.vehicle, "timeline"))?;
    bar.finish_and_clear();
    write_out(&args.out, &timeline_files(&vehicle, &run), args.force)?;
    if args.json {
        print_out(&format!(
            "{}\n",
            serde_json::to_string_pretty(&timeline_json(&vehicle, &run))?
        ))
    } else {
        print_out(&format!(
            "{}open {}\n",
            timeline_table(&vehicle, &run),
            args.out.join("report.html").display()
        ))
    }
}

/// `simulate --from T0 --to T1`: the time-varying simulation across timeline slices.
#[derive(Args)]
pub(crate) struct SpanArgs {
    /// Flight time of the start of a time-varying run, s: the linear model interpolated between
    /// timeline slices (docs/timeline.md); needs --to.
    #[arg(long, requires = "to", allow_hyphen_values = true)]
    from: Option<f64>,
    /// Flight time of the end of a time-varying run, s; needs --from.
    #[arg(long, requires = "from", allow_hyphen_values = true)]
    to: Option<f64>,
    /// Largest spacing of the slices of a time-varying run, s (default 1).
    #[arg(long, requires = "from")]
    slice_step: Option<f64>,
}

impl SpanArgs {
    /// Whether a time-varying run was asked for.
    pub(crate) fn given(&self) -> bool {
        self.from.is_some() || self.to.is_some()
    }
}

pub(crate) fn simulate_span(args: &crate::SimulateArgs) -> Result<()> {
    const SPAN: &str = "--from/--to";
    for (flag, given, why) in [
        ("--nonlinear", args.nonlinear, "the time-varying run interpolates the slices' linear models; the nonlinear equations are built for one slice"),
        ("--time", args.variant.structure.time.is_some(), "the span sets the flight times"),
        ("--duration", args.duration.is_some(), "the span sets the duration"),
        ("--loads", args.loads, "load recovery is for one slice"),
        ("--gravity", args.gravity, "the linear model has no gravity (docs/dynamics.md §5)"),
    ] {
        if given {
            bail!("{flag} cannot be combined with {SPAN}: {why}");
        }
    }
    let (vehicle, options) = args.variant.load(&args.vehicle, args.control)?;
    let span = &args.span;
    let request = VaryingRequest {
        options,
        settings: crate::ode_settings(args)?,
        from: span.from.unwrap_or_default(),
        to: span.to.unwrap_or_default(),
        slice_step: span.slice_step.unwrap_or(DEFAULT_SLICE_STEP),
    };
    let run = run_varying(&vehicle, &request)
        .with_context(|| failed(&args.vehicle, "time-varying simulation"))?;
    args.output.emit(
        &varying_json(&vehicle, &run),
        &varying_table(&vehicle, &run),
        || varying_files(&vehicle, &run),
    )
}
